#include "dicom/uid.h"

#include <algorithm>
#include <random>

namespace hdrvr::dicom {

std::string uidFromUuid(const std::array<std::uint8_t, 16>& uuid) {
    // Long division of the 128-bit big-endian number by 10, one byte at a time, until it is zero.
    std::array<std::uint8_t, 16> n = uuid;
    std::string digits;
    bool zero = false;
    while (!zero) {
        unsigned rem = 0;
        zero = true;
        for (auto& byte : n) {
            const unsigned cur = rem * 256 + byte;
            byte = static_cast<std::uint8_t>(cur / 10);
            rem = cur % 10;
            zero = zero && byte == 0;
        }
        digits.push_back(static_cast<char>('0' + rem));
    }
    std::reverse(digits.begin(), digits.end());
    return "2.25." + digits;
}

std::string generateUid() {
    // std::random_device is non-deterministic on Linux (libstdc++ draws each value from the CPU's
    // RDRAND/RDSEED or the kernel's entropy pool): no seed to repeat between runs, and one instance
    // per call shares no state between threads.
    std::random_device rd;
    std::array<std::uint8_t, 16> uuid{};
    for (size_t i = 0; i < uuid.size(); i += 4) {
        const std::uint32_t r = rd();
        for (size_t b = 0; b < 4; ++b) uuid[i + b] = static_cast<std::uint8_t>(r >> (8 * b));
    }
    // RFC 4122 §4.4: version 4 in the high nibble of octet 6, variant 10x in the top bits of octet 8.
    uuid[6] = static_cast<std::uint8_t>((uuid[6] & 0x0F) | 0x40);
    uuid[8] = static_cast<std::uint8_t>((uuid[8] & 0x3F) | 0x80);
    return uidFromUuid(uuid);
}

bool isValidUid(std::string_view uid) {
    if (uid.empty() || uid.size() > 64) return false;
    size_t start = 0;
    while (true) {
        const size_t dot = std::min(uid.find('.', start), uid.size());
        const std::string_view c = uid.substr(start, dot - start);
        if (c.empty() || (c.size() > 1 && c.front() == '0')) return false;
        if (!std::all_of(c.begin(), c.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) return false;
        if (dot == uid.size()) return true;
        start = dot + 1;
    }
}

}  // namespace hdrvr::dicom
