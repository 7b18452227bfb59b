#pragma once
// Writing a DICOM file the one way: encoded in memory, then put in place whole with checked writes
// (core/output_set.h's writeFileAtomically), so a reader never sees a part of it and a full disk is
// reported with the system's reason rather than DCMTK's stream states ("I/O suspension"). Internal
// to src/dicom (its interface names DCMTK types).
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcfilefo.h>

#include <filesystem>
#include <string>

namespace hdrvr::dicom {

// The whole file (preamble, meta header, data set) as DcmFileFormat::saveFile would write it, in
// `xfer`. Throws OutputError naming `name` when DCMTK cannot encode it.
std::string encodeDicomFile(DcmFileFormat& ff, E_TransferSyntax xfer, const std::string& name);

// encodeDicomFile, then writeFileAtomically to `file`. Throws OutputError naming the file.
void writeDicomFileAtomically(DcmFileFormat& ff, E_TransferSyntax xfer, const std::filesystem::path& file);

// UTC date and time of the write as DA and TM (PS3.5 §6.2); the writer adds the offset
// (TimezoneOffsetFromUTC "+0000") that says they are UTC.
struct WriteTime {
    std::string date, time;
};
WriteTime writeTimeUtc();

}  // namespace hdrvr::dicom
