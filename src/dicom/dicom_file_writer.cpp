#include "dicom/dicom_file_writer.h"

#include "core/error.h"
#include "core/output_set.h"

#include <dcmtk/dcmdata/dcostrmb.h>

#include <chrono>
#include <cstdio>
#include <vector>

namespace hdrvr::dicom {

std::string encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, const std::string& name) {
    std::string bytes;
    std::vector<char> buffer(size_t(1) << 20);
    DcmOutputBufferStream out(buffer.data(), static_cast<offile_off_t>(buffer.size()));
    const auto drain = [&] {
        void* part = nullptr;
        offile_off_t length = 0;
        out.flushBuffer(part, length);
        bytes.append(static_cast<const char*>(part), static_cast<size_t>(length));
    };
    ff.transferInit();
    OFCondition c;
    // The stream asks for its buffer to be emptied (EC_StreamNotifyClient) each time it is full.
    while ((c = ff.write(out, xfer, EET_UndefinedLength, nullptr, EGL_recalcGL)) == EC_StreamNotifyClient) drain();
    if (c.good()) {
        out.flush();
        drain();
    }
    ff.transferEnd();
    if (c.bad()) throw OutputError("cannot encode " + name + " as DICOM: " + c.text());
    return bytes;
}

void writeDicomFileAtomically(DcmFileFormat& ff, E_TransferSyntax xfer, const std::filesystem::path& file) {
    writeFileAtomically(file, encodeDicomFile(ff, xfer, file.string()));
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
