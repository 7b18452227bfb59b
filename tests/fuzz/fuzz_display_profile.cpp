// libFuzzer target: the display-profile JSON parser and validator must refuse or accept, never crash.
#include "core/error.h"
#include "hdr/io/profile_json.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto p = hdrvr::parseDisplayProfile(text, "fuzz.json");
        // Accepted profiles must round-trip and give finite figures.
        const auto q = hdrvr::parseDisplayProfile(hdrvr::displayProfileToJson(p), "fuzz-roundtrip.json");
        if (!(q.jndMax().value >= q.jndMin().value)) __builtin_trap();
    } catch (const hdrvr::InputError&) {
    }
    return 0;
}
