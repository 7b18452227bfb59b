#include "dicom/dicom_file_writer.h"

#include "core/error.h"
#include "core/output_set.h"

#include <dcmtk/dcmdata/dcostrmb.h>

#include <chrono>
#include <cstdio>
#include <memory>

namespace hdrvr::dicom {

void encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, const std::string& name,
                     const std::function<void(std::string_view)>& sink) {
    // Not zeroed: the stream only hands out what it wrote. Small enough to stay in cache between
    // DCMTK's copy in and the sink's copy out.
    constexpr size_t kBuffer = size_t(256) << 10;
    const auto buffer = std::make_unique_for_overwrite<char[]>(kBuffer);
    DcmOutputBufferStream out(buffer.get(), static_cast<offile_off_t>(kBuffer));
    const auto drain = [&] {
        void* part = nullptr;
        offile_off_t length = 0;
        out.flushBuffer(part, length);
        if (length > 0) sink(std::string_view(static_cast<const char*>(part), static_cast<size_t>(length)));
    };
    ff.transferInit();
    OFCondition c;
    try {
        // The stream asks for its buffer to be emptied (EC_StreamNotifyClient) each time it is full.
        while ((c = ff.write(out, xfer, EET_UndefinedLength, nullptr, EGL_recalcGL)) == EC_StreamNotifyClient) drain();
        if (c.good()) {
            out.flush();
            drain();
        }
    } catch (...) {
        ff.transferEnd();
        throw;
    }
    ff.transferEnd();
    if (c.bad()) throw OutputError("cannot encode " + name + " as DICOM: " + c.text());
}

std::string encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, const std::string& name) {
    std::string bytes;
    encodeDicomFile(ff, xfer, name, [&](std::string_view part) { bytes.append(part); });
    return bytes;
}

void encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, AtomicFile& file, const std::string& name) {
    encodeDicomFile(ff, xfer, name, [&](std::string_view part) { file.write(part); });
}

void writeDicomFileAtomically(DcmFileFormat& ff, E_TransferSyntax xfer, const std::filesystem::path& file) {
    AtomicFile f(file);
    encodeDicomFile(ff, xfer, f, file.string());
    f.commit();
}

WriteTime writeTimeUtc() {
    using namespace std::chrono;
    const auto now = floor<seconds>(system_clock::now());
    const auto day = floor<days>(now);
    const year_month_day ymd{day};
    const hh_mm_ss hms{now - day};
    char d[16], t[16];
    std::snprintf(d, sizeof d, "%04d%02u%02u", static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()),
                  static_cast<unsigned>(ymd.day()));
    std::snprintf(t, sizeof t, "%02d%02d%02d", static_cast<int>(hms.hours().count()), static_cast<int>(hms.minutes().count()),
                  static_cast<int>(hms.seconds().count()));
    return {d, t};
}

}  // namespace hdrvr::dicom
