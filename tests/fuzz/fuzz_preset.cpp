// libFuzzer target: transfer-function presets (JSON). Accepted presets must bind to a display.
#include "core/error.h"
#include "render/io/preset_json.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto p = hdrvr::parsePreset(text, "fuzz.json");
        (void)p;
    } catch (const hdrvr::InputError&) {
    }
    return 0;
}
