#include "app/sources/volume_source.h"

#include "dicom/head_phantom.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "render/io/nrrd.h"
#include "render/io/raw_volume.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>

namespace hdrvr::sources {
namespace fs = std::filesystem;

enum class Format { Dicom, Nrrd, StanfordCtHead, Raw };

struct SourceDetail {
    Format format = Format::Dicom;
    dicom::ScanReport dicom;          // Format::Dicom
    std::shared_ptr<const Volume> nrrd;  // Format::Nrrd: read whole by the scan (its header is most of the cost of listing it)
    RawVolumeSpec raw;                // Format::Raw
};

namespace {

// The accepted inputs, for the messages that say what was expected.
constexpr const char* kAccepted =
    "a DICOM folder, DICOMDIR or file, a NRRD file (.nrrd/.nhdr), a Stanford CT head folder or a raw volume "
    "FILE:WxHxD:TYPE[:SXxSYxSZ]";

SourceScan single(const fs::path& path, std::shared_ptr<SourceDetail> detail, Candidate c, int files) {
    SourceScan scan;
    scan.path = path;
    scan.series.push_back(std::move(c));
    scan.filesSeen = files;
    scan.detail = std::move(detail);
    return scan;
}

SourceScan scanRaw(const std::string& text) {
    auto detail = std::make_shared<SourceDetail>();
    detail->format = Format::Raw;
    detail->raw = parseRawVolumeSpec(text);
    Candidate c;
    c.label = detail->raw.file.filename().string();
    c.kind = "raw";
    c.dims = detail->raw.dims;
    c.spacing_mm = detail->raw.spacing_mm;
    c.slices = detail->raw.dims[2];
    return single(text, std::move(detail), std::move(c), 1);
}

SourceScan scanDicom(const fs::path& path, const ProgressCallback& progress) {
    auto detail = std::make_shared<SourceDetail>();
    detail->dicom = dicom::scanSeries(path, progress);
    const dicom::ScanReport& report = detail->dicom;
    SourceScan scan;
    scan.path = path;
    for (const auto& s : report.series) {
        Candidate c;
        c.label = "series " + std::to_string(s.number) + (s.stack ? " #" + std::to_string(s.stack) : std::string());
        c.kind = s.kind;
        c.modality = s.modality;
        c.description = s.description;
        c.dims = s.dims;
        c.spacing_mm = s.spacing_mm;
        c.slices = s.slices;
        c.warnings = s.warnings;
        if (!s.splitReason.empty()) c.warnings.push_back("split from its series: " + s.splitReason);
        c.patientName = s.patientName;
        c.patientId = s.patientId;
        scan.series.push_back(std::move(c));
    }
    scan.filesSeen = report.filesSeen;
    scan.skippedFiles = report.skippedFiles;
    for (const auto& k : report.skipped) scan.skipped.push_back(k.path + ": " + k.reason);
    scan.warnings = report.warnings;
    if (report.duplicateInstances > 0)
        scan.warnings.push_back(std::to_string(report.duplicateInstances) + " duplicate instances (same SOP Instance UID) dropped");
    scan.detail = std::move(detail);
    return scan;
}

// The series' warnings come again in the loader's report: each is listed once.
void addOnce(std::vector<std::string>& to, std::string w) {
    if (std::find(to.begin(), to.end(), w) == to.end()) to.push_back(std::move(w));
}

}  // namespace

SourceScan scanSource(const fs::path& path, const ProgressCallback& progress) {
    const std::string text = path.string();
    std::error_code ec;
    // A raw spec "FILE:WxHxD:TYPE" names a file that exists only without the suffix.
    if (!fs::exists(path, ec) && text.find(':') != std::string::npos) return scanRaw(text);
    if (!fs::exists(path, ec)) throw InputError("'" + text + "' does not exist; expected " + kAccepted);
    const std::string ext = path.extension().string();
    if (ext == ".nrrd" || ext == ".nhdr") {
        auto detail = std::make_shared<SourceDetail>();
        detail->format = Format::Nrrd;
        detail->nrrd = std::make_shared<const Volume>(readNrrd(path));
        const Volume& v = *detail->nrrd;
        Candidate c;
        c.label = path.filename().string();
        c.kind = "volume";
        c.modality = v.modality;
        c.description = v.description.empty() ? "NRRD" : v.description;
        c.dims = v.dims;
        c.spacing_mm = v.spacing_mm;
        c.slices = v.dims[2];
        return single(path, std::move(detail), std::move(c), 1);
    }
    if (isStanfordCtHeadFolder(path)) {
        auto detail = std::make_shared<SourceDetail>();
        detail->format = Format::StanfordCtHead;
        int n = 0;
        for (const auto& f : fs::directory_iterator(path, ec))
            if (f.path().filename().string().rfind("CThead.", 0) == 0) ++n;
        Candidate c;
        c.label = path.filename().string();
        c.kind = "raw";
        c.description = "Stanford CT head (raw 16-bit slices)";
        c.dims = {256, 256, n};
        c.spacing_mm = {1, 1, 2};
        c.slices = n;
        return single(path, std::move(detail), std::move(c), n);
    }
    return scanDicom(path, progress);
}

int chooseCandidate(const SourceScan& scan, const std::string& uidOrIndex) {
    if (scan.series.empty())
        throw InputError("'" + scan.path.string() + "' holds no DICOM series, NRRD or Stanford CT head; expected " + kAccepted);
    if (!scan.detail || scan.detail->format != Format::Dicom) return 0;  // the only volume of the file
    const dicom::ScanReport& report = scan.detail->dicom;
    const dicom::SeriesInfo* pick = uidOrIndex.empty() ? dicom::defaultSeries(report) : &dicom::selectSeries(report, uidOrIndex);
    return static_cast<int>(pick - report.series.data());
}

LoadedVolume loadCandidate(const SourceScan& scan, int index, const ProgressCallback& progress) {
    if (!scan.detail || index < 0 || index >= int(scan.series.size()))
        throw InputError("series index " + std::to_string(index) + " is not in the scan of '" + scan.path.string() + "' (0.." +
                         std::to_string(int(scan.series.size()) - 1) + ")");
    const SourceDetail& d = *scan.detail;
    const Candidate& c = scan.series[static_cast<size_t>(index)];
    LoadedVolume out;
    out.label = c.label;
    out.patientName = c.patientName;
    out.patientId = c.patientId;
    out.source = scan.path.string();
    out.input = scan.path.string();
    switch (d.format) {
    case Format::Raw:
        if (progress && !progress(0.0, "load")) throw Cancelled();
        out.volume = std::make_shared<Volume>(readRawVolume(d.raw));
        out.source = "raw:" + out.source;
        break;
    case Format::StanfordCtHead:
        out.volume = std::make_shared<Volume>(readStanfordCtHead(scan.path, progress));
        break;
    case Format::Nrrd:
        out.volume = std::make_shared<Volume>(*d.nrrd);
        break;
    case Format::Dicom: {
        const dicom::SeriesInfo& s = d.dicom.series[static_cast<size_t>(index)];
        dicom::LoadOptions lo;
        lo.progress = progress;
        dicom::LoadedVolume loaded = dicom::loadSeries(s, lo);
        out.volume = std::make_shared<Volume>(std::move(loaded.volume));
        out.source += " (series " + std::to_string(s.number) + ")";
        out.seriesUid = s.uid;
        out.studyUid = s.studyUid;
        out.selector = s.uid + (s.stack ? "#" + std::to_string(s.stack) : std::string());
        if (!s.frames.empty()) out.dicomInstance = s.frames.front().path;
        // What the series browser listed (tilt, spacing, why it was split, the folder's own) travels
        // with the volume, before the loader's, so that it is seen even when nobody looked at the list.
        for (const auto& w : c.warnings) addOnce(out.warnings, w);
        for (const auto& w : scan.warnings) addOnce(out.warnings, w);
        for (const auto& k : d.dicom.skipped) addOnce(out.warnings, "skipped " + fs::path(k.path).filename().string() + ": " + k.reason);
        for (auto& w : loaded.report.warnings) addOnce(out.warnings, std::move(w));
        break;
    }
    }
    if (d.format != Format::Dicom && progress) progress(1.0, "load");
    return out;
}

LoadedVolume loadBuiltInPhantom(const ProgressCallback& progress) {
    LoadedVolume out;
    out.volume = std::make_shared<Volume>(dicom::loadDefaultPhantom({}, progress));
    out.label = "built-in head phantom";
    out.source = "built-in phantom";
    if (out.volume->description.empty()) out.volume->description = out.label;
    return out;
}

LoadedVolume resolveVolume(const std::string& input, const std::string& rawSpec, const std::string& series,
                           const ProgressCallback& progress) {
    if (!rawSpec.empty()) return loadCandidate(scanRaw(rawSpec), 0, progress);
    if (input.empty()) return loadBuiltInPhantom(progress);
    const SourceScan scan = scanSource(input, progress);
    if (scan.series.empty())
        throw InputError("INPUT '" + input + "' holds no DICOM series, NRRD or Stanford CT head; expected one of them or --raw "
                         "FILE:WxHxD:TYPE[:SXxSYxSZ]");
    return loadCandidate(scan, chooseCandidate(scan, series), progress);
}

LoadedVolume loadStudy(const std::string& path, const std::string& selector, const std::string& seriesUid,
                       const std::string& studyUid, const std::string& sceneFile, const ProgressCallback& progress) {
    if (path.empty()) return loadBuiltInPhantom(progress);
    std::string uids;
    if (!seriesUid.empty()) uids += "Series Instance UID " + seriesUid;
    if (!studyUid.empty()) uids += std::string(uids.empty() ? "" : ", ") + "Study Instance UID " + studyUid;
    const std::string what = "scene '" + sceneFile + "': study '" + path + "'" + (uids.empty() ? "" : " (" + uids + ")");
    std::error_code ec;
    // A raw spec names a file that exists only without its ":WxHxD:TYPE" suffix.
    const std::string file = path.find(':') != std::string::npos && !fs::exists(path, ec) ? path.substr(0, path.find(':')) : path;
    if (!fs::exists(file, ec)) throw InputError(what + " does not exist (moved or deleted?); open the study and save the scene again");
    LoadedVolume out;
    try {
        const SourceScan scan = scanSource(path, progress);
        out = loadCandidate(scan, chooseCandidate(scan, selector), progress);
    } catch (const InputError& e) {
        throw InputError(what + ": " + e.what());
    }
    if ((!seriesUid.empty() && out.seriesUid != seriesUid) || (!studyUid.empty() && out.studyUid != studyUid))
        throw InputError(what + " now holds Series Instance UID '" + out.seriesUid + "', Study Instance UID '" + out.studyUid +
                         "': not the scene's study");
    return out;
}

std::string reportSource(const LoadedVolume& loaded, bool showPhi) {
    if (showPhi || loaded.source == "built-in phantom") return loaded.source;
    // FNV-1a (64 bit) of the whole text: stable across runs and machines, and says nothing of it.
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : loaded.source) h = (h ^ c) * 1099511628211ull;
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    const std::string kind = loaded.source.rfind("raw:", 0) == 0 ? "raw volume" : "input";
    return kind + " #" + hex + " (path withheld; --show-phi stores it)";
}

}  // namespace hdrvr::sources
