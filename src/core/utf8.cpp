#include "core/utf8.h"

#include <cstdint>
#include <cstdio>

namespace hdrvr {

namespace {

// Length of the well-formed UTF-8 sequence at text[i], or 0 (RFC 3629 §4, the table of valid
// second bytes).
std::size_t sequenceLength(std::string_view text, std::size_t i) {
    const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
    const std::uint8_t b0 = byte(i);
    const std::size_t left = text.size() - i;
    const auto cont = [&](std::size_t k) { return k < left && (byte(i + k) & 0xC0) == 0x80; };
    if (b0 < 0x80) return 1;
    if (b0 >= 0xC2 && b0 <= 0xDF) return cont(1) ? 2 : 0;
    if (b0 >= 0xE0 && b0 <= 0xEF) {
        if (left < 2) return 0;
        const std::uint8_t b1 = byte(i + 1);
        const bool ok = b0 == 0xE0 ? (b1 >= 0xA0 && b1 <= 0xBF) : b0 == 0xED ? (b1 >= 0x80 && b1 <= 0x9F) : cont(1);
        return ok && cont(2) ? 3 : 0;
    }
    if (b0 >= 0xF0 && b0 <= 0xF4) {
        if (left < 2) return 0;
        const std::uint8_t b1 = byte(i + 1);
        const bool ok = b0 == 0xF0 ? (b1 >= 0x90 && b1 <= 0xBF) : b0 == 0xF4 ? (b1 >= 0x80 && b1 <= 0x8F) : cont(1);
        return ok && cont(2) && cont(3) ? 4 : 0;
    }
    return 0;
}

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

}  // namespace

std::string validUtf8(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t n = sequenceLength(text, i);
        if (n == 0) {
            out += kReplacement;
            ++i;
        } else {
            out.append(text.substr(i, n));
            i += n;
        }
    }
    return out;
}

std::string printableText(std::string_view text, std::size_t maxBytes) {
    const bool cut = text.size() > maxBytes;
    const std::string valid = validUtf8(text.substr(0, maxBytes));
    std::string out;
    for (std::size_t i = 0; i < valid.size(); ++i) {
        const auto c = static_cast<std::uint8_t>(valid[i]);
        // C1 controls are U+0080…U+009F, in UTF-8 0xC2 0x80…0x9F.
        const bool c1 = c == 0xC2 && i + 1 < valid.size() && static_cast<std::uint8_t>(valid[i + 1]) <= 0x9F;
        if (c < 0x20 || c == 0x7F || c1) {
            const std::uint8_t code = c1 ? static_cast<std::uint8_t>(valid[++i]) : c;
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", code);
            out += buf;
        } else {
            out += static_cast<char>(c);
        }
    }
    if (cut) out += "…";
    return out;
}

}  // namespace hdrvr
