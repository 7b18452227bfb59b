#pragma once
// The one exception type of hdrvr's libraries and the subtypes a caller branches on. Messages name
// the object, the bad value and what was expected, with units (STYLE.md §5). The CLI maps each
// subtype to its documented exit code in one place (src/app/main.cpp); anything else is exit 1.
#include <stdexcept>
#include <string>

namespace hdrvr {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The command line asks for something that cannot be done as given (a missing option, options that
// exclude each other, nothing to do); the CLI maps it to exit code 2.
class UsageError : public Error {
public:
    using Error::Error;
};

// Input that a user handed us (a file, a field, a value) is wrong; the CLI maps it to exit code 3.
class InputError : public Error {
public:
    using Error::Error;
};

// The output cannot be written (a folder that is busy, refused, read-only, full; an encoder that
// failed); the CLI maps it to exit code 4. The message names the file or folder and the reason.
class OutputError : public Error {
public:
    using Error::Error;
};

// A peer on the network cannot be reached, does not answer in time or drops the connection while
// work is under way (a PACS node); the CLI maps it to exit code 6. The message names the node and
// what happened. A peer that answers but refuses (a wrong AE title) is an InputError: the node as
// configured is wrong.
class NetworkError : public Error {
public:
    using Error::Error;
};

// Long work was cancelled through a progress callback; the CLI maps it to exit code 5.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace hdrvr
