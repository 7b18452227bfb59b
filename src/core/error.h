#pragma once
// The one exception type of hdrvr's libraries. Messages name the object, the bad value and what was
// expected, with units (STYLE.md §5). Subtypes exist only where a caller branches on them.
#include <stdexcept>
#include <string>

namespace hdrvr {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Input that a user handed us (a file, a field, a value) is wrong; the CLI maps it to exit code 3.
class InputError : public Error {
public:
    using Error::Error;
};

// Long work was cancelled through a progress callback.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace hdrvr
