#include "dicom/net/instance_folder.h"

#include "core/error.h"
#include "dicom/dcmtk_io.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <algorithm>

namespace hdrvr::dicom::net {
namespace fs = std::filesystem;

namespace {

std::string text(DcmItem* ds, const DcmTagKey& tag) {
    OFString v;
    if (ds && ds->findAndGetOFStringArray(tag, v).good()) return std::string(v.c_str());
    return {};
}

}  // namespace

bool isUid(const std::string& s) {
    return !s.empty() && s.size() <= 64 && s.front() != '.' &&
           std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || c == '.'; });
}

void checkUid(const std::string& uid, const std::string& what) {
    if (!isUid(uid)) throw InputError(what + " '" + uid + "' is not a DICOM UID (digits and dots, at most 64)");
}

const std::vector<std::string>& uncompressedTransferSyntaxes() {
    static const std::vector<std::string> v = {UID_LittleEndianExplicitTransferSyntax, UID_LittleEndianImplicitTransferSyntax,
                                               UID_BigEndianExplicitTransferSyntax};
    return v;
}

const std::vector<std::string>& compressedTransferSyntaxes() {
    static const std::vector<std::string> v = {
        UID_JPEGLSLosslessTransferSyntax,          UID_JPEG2000LosslessOnlyTransferSyntax, UID_RLELosslessTransferSyntax,
        UID_JPEGProcess14SV1TransferSyntax,        UID_DeflatedExplicitVRLittleEndianTransferSyntax,
        UID_JPEG2000TransferSyntax,                UID_JPEGLSLossyTransferSyntax,          UID_JPEGProcess1TransferSyntax,
        UID_JPEGProcess2_4TransferSyntax};
    return v;
}

bool isDecodableTransferSyntax(const std::string& uid) {
    const auto& a = uncompressedTransferSyntaxes();
    const auto& b = compressedTransferSyntaxes();
    return std::find(a.begin(), a.end(), uid) != a.end() || std::find(b.begin(), b.end(), uid) != b.end();
}

fs::path instancePath(const fs::path& outDir, const std::string& sopInstanceUid) { return outDir / (sopInstanceUid + ".dcm"); }

bool holdsInstances(const fs::path& dir) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.front() != '.' && it->path().extension() == ".dcm") return true;
    }
    return false;
}

void createInstanceFolder(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw OutputError("cannot create folder " + dir.string() + ": " + ec.message());
}

std::string studyDateKey(const StudyQuery& q) {
    const auto check = [](const std::string& d, const char* what) {
        if (!d.empty() && (d.size() != 8 || !std::all_of(d.begin(), d.end(), [](char c) { return c >= '0' && c <= '9'; })))
            throw InputError(std::string("study date ") + what + " '" + d + "' is not a date YYYYMMDD");
    };
    check(q.dateFrom, "from");
    check(q.dateTo, "to");
    if (q.dateFrom.empty() && q.dateTo.empty()) return {};
    if (q.dateFrom == q.dateTo) return q.dateFrom;
    return q.dateFrom + "-" + q.dateTo;
}

void sortStudies(std::vector<StudyMatch>& studies) {
    std::sort(studies.begin(), studies.end(), [](const StudyMatch& a, const StudyMatch& b) {
        return std::pair(a.studyDate, a.studyInstanceUid) < std::pair(b.studyDate, b.studyInstanceUid);
    });
}

void sortSeries(std::vector<SeriesMatch>& series) {
    std::sort(series.begin(), series.end(), [](const SeriesMatch& a, const SeriesMatch& b) {
        return std::pair(a.seriesNumber.value_or(0), a.seriesInstanceUid) < std::pair(b.seriesNumber.value_or(0), b.seriesInstanceUid);
    });
}

std::vector<SendItem> collectSendItems(const std::vector<fs::path>& inputs, SendResult& out) {
    registerDecoders();
    std::vector<fs::path> files;
    for (const fs::path& in : inputs) {
        std::error_code ec;
        if (fs::is_directory(in, ec)) {
            std::vector<fs::path> found;
            for (auto it = fs::recursive_directory_iterator(in, fs::directory_options::skip_permission_denied, ec);
                 !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
                if (it->is_regular_file(ec)) found.push_back(it->path());
            if (ec) throw InputError("cannot read folder " + in.string() + ": " + ec.message());
            std::sort(found.begin(), found.end());
            files.insert(files.end(), found.begin(), found.end());
        } else if (fs::is_regular_file(in, ec)) {
            files.push_back(in);
        } else {
            throw InputError("cannot send " + in.string() + ": no such file or folder");
        }
    }
    std::vector<SendItem> items;
    for (const fs::path& f : files) {
        DcmFileFormat ff;
        // Headers only: pixel data (anything over 4 KiB) is read when the instance is sent.
        if (ff.loadFile(f.c_str(), EXS_Unknown, EGL_noChange, 4096, ERM_autoDetect).bad()) {
            out.skipped.push_back(f.string() + ": not DICOM");
            continue;
        }
        SendItem it{f, text(ff.getMetaInfo(), DCM_MediaStorageSOPClassUID), text(ff.getMetaInfo(), DCM_TransferSyntaxUID),
                    text(ff.getDataset(), DCM_SOPInstanceUID)};
        if (it.sopClass.empty()) it.sopClass = text(ff.getDataset(), DCM_SOPClassUID);
        if (it.transferSyntax.empty()) it.transferSyntax = DcmXfer(ff.getDataset()->getOriginalXfer()).getXferID();
        if (it.sopClass == UID_MediaStorageDirectoryStorage || it.sopClass.empty() || it.sopInstanceUid.empty()) {
            out.skipped.push_back(f.string() + ": not a DICOM instance (no SOP class or instance UID, or a DICOMDIR)");
            continue;
        }
        items.push_back(std::move(it));
    }
    if (items.empty()) throw InputError("nothing to send: no DICOM instance among the " + std::to_string(files.size()) + " files given");
    return items;
}

}  // namespace hdrvr::dicom::net
