#pragma once
// What the DIMSE and the DICOMweb clients share: a retrieved instance is OUT/SOP_INSTANCE_UID.dcm
// (so a retrieve by either protocol resumes the other's folder), UIDs checked before they name a
// file, the study date range as both protocols spell it, the order of matches, and the instances
// a send is given.
#include "dicom/net/dimse_client.h"

#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr::dicom::net {

// A UID as a file name: digits and dots only, 1..64 characters (PS3.5 §9.1), so an archive cannot
// name a file outside the folder ("../x") or a hidden one.
bool isUid(const std::string& s);
// Throws InputError naming `what` and the value unless isUid(uid).
void checkUid(const std::string& uid, const std::string& what);

// The transfer syntaxes a retrieve accepts: the uncompressed ones (what every archive can send
// without transcoding), then the compressed ones the importer decodes (dcmtk_io.cpp: DCMTK's JPEG,
// JPEG-LS and RLE decoders, OpenJPEG for JPEG 2000, dcmdata's zlib for deflate).
const std::vector<std::string>& uncompressedTransferSyntaxes();
const std::vector<std::string>& compressedTransferSyntaxes();
bool isDecodableTransferSyntax(const std::string& uid);

// Where the retrieved instance `sopInstanceUid` goes in `outDir`.
std::filesystem::path instancePath(const std::filesystem::path& outDir, const std::string& sopInstanceUid);

// Whether `dir` holds a retrieved instance already (a SOP_INSTANCE_UID.dcm, not a temporary file):
// a retrieve into a folder that holds none asks for everything at once, without listing first.
bool holdsInstances(const std::filesystem::path& dir);

// Creates `dir` (and its parents); throws OutputError naming it.
void createInstanceFolder(const std::filesystem::path& dir);

// The StudyDate matching key of `q`: "", one date, or FROM-TO with either end open (PS3.4
// C.2.2.2.5; QIDO-RS takes the same form, PS3.18 §8.3.4.1). Throws InputError for a date that is
// not YYYYMMDD.
std::string studyDateKey(const StudyQuery& q);

// The order both clients list matches in, whatever order the archive answered in: studies by date
// (then UID), series by number (then UID).
void sortStudies(std::vector<StudyMatch>& studies);
void sortSeries(std::vector<SeriesMatch>& series);

struct SendItem {
    std::filesystem::path file;
    std::string sopClass, transferSyntax, sopInstanceUid;
};

// The DICOM instances among `inputs` (files, or folders searched recursively, in name order),
// read up to their headers. Files that are not instances go to out.skipped with the reason. Throws
// InputError for an input that does not exist, and when no instance is found.
std::vector<SendItem> collectSendItems(const std::vector<std::filesystem::path>& inputs, SendResult& out);

}  // namespace hdrvr::dicom::net
