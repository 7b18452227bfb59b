#pragma once
// Text that came from outside (a DICOM attribute whose character set could not be decoded, a file
// name in a legacy encoding, the bytes of a binary file) made safe to put where only valid UTF-8 or
// printable text belongs: a JSON document, a terminal, a message.
#include <string>
#include <string_view>

namespace hdrvr {

// `text` with every byte sequence that is not well-formed UTF-8 (RFC 3629: no overlongs, no
// surrogates, nothing above U+10FFFF) replaced by U+FFFD; valid text is returned unchanged.
std::string validUtf8(std::string_view text);

// validUtf8(text) with control characters (C0, DEL, C1) written as \xNN, so that a
// message quoting a file's bytes cannot move the cursor, ring the bell or switch the terminal's
// character set; at most `maxBytes` of the input are quoted, then "…".
std::string printableText(std::string_view text, std::size_t maxBytes = 80);

}  // namespace hdrvr
