// libFuzzer target: photometer measurement files (CSV and DCMTK .lut). The first byte picks the
// reader ('L' → .lut, else CSV) so one corpus exercises both; bad input must be refused, never crash.
#include "hdr/display/characteristic_curve.h"
#include "core/error.h"
#include "hdr/display/measurements.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        const auto m = data[0] == 'L' ? hdrvr::parseDcmtkCharacteristic(text, "fuzz.lut")
                                      : hdrvr::parseMeasurementsCsv(text, "fuzz.csv");
        (void)m;
    } catch (const hdrvr::InputError&) {
    }
    return 0;
}
