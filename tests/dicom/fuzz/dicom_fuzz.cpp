// libFuzzer target over the parse-and-assemble path: one input = one file's bytes, read as a DICOM
// file header (readFrameHeaders), as a DICOMDIR, grouped into series and, when small, loaded.
// Any exception other than hdrvr::Error is a finding; so is every crash, leak or ASan report.
#include "dicom/dcmtk_io.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace hdrvr::dicom;
    static const std::filesystem::path file =
        std::filesystem::temp_directory_path() / ("hdrvr-fuzz-" + std::to_string(::getpid()) + ".dcm");
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    auto read = readFrameHeaders(file);
    if (read.isDicomdir) (void)readDicomdir(file);
    auto report = groupSeries(std::move(read.frames));
    for (const auto& s : report.series) {
        LoadOptions o;
        o.maxVoxels = 1u << 22;
        try {
            (void)loadSeries(s, o);
        } catch (const hdrvr::Error&) {
            // Refusing bad input with a message is the expected outcome.
        }
    }
    return 0;
}
