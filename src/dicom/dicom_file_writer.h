#pragma once
// Writing a DICOM file the one way: encoded in memory, then put in place whole with checked writes
// (core/output_set.h's writeFileAtomically), so a reader never sees a part of it and a full disk is
// reported with the system's reason rather than DCMTK's stream states ("I/O suspension"). Internal
// to src/dicom (its interface names DCMTK types).
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcfilefo.h>

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace hdrvr {
class AtomicFile;
}

namespace hdrvr::dicom {

// The whole file (preamble, meta header, data set) as DcmFileFormat::saveFile would write it, in
// `xfer`. Throws OutputError naming `name` when DCMTK cannot encode it.
std::string encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, const std::string& name);
// The same bytes handed to `sink` in parts as they are encoded (at most 256 KiB each), so that a
// file is never held whole in memory on its way to disk. Throws what `sink` throws, or as above.
void encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, const std::string& name,
                     const std::function<void(std::string_view)>& sink);
// The same, written into `file` (not committed: the caller chooses when and under which name).
void encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, AtomicFile& file, const std::string& name);

// encodeDicomFile, then writeFileAtomically to `file`. Throws OutputError naming the file.
void writeDicomFileAtomically(DcmFileFormat& ff, E_TransferSyntax xfer, const std::filesystem::path& file);

// UTC date and time of the write as DA and TM (PS3.5 §6.2); the writer adds the offset
// (TimezoneOffsetFromUTC "+0000") that says they are UTC.
struct WriteTime {
    std::string date, time;
};
WriteTime writeTimeUtc();

}  // namespace hdrvr::dicom
