#include "dicom/series_scanner.h"

#include "dicom/dcmtk_io.h"
#include "core/error.h"
#include "core/output_set.h"
#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <set>
#include <system_error>
#include <tuple>

namespace hdrvr::dicom {

namespace {

std::string kindOf(const FrameHeader& f) {
    if (f.isLocalizer()) return "localizer";
    if (f.isSecondaryCapture()) return "secondary_capture";
    return "volume";
}

// What makes two frames of one series belong to different stacks (before positions are looked at).
std::string stackKey(const FrameHeader& f) {
    std::string k = std::to_string(f.rows) + "x" + std::to_string(f.columns) + "|" + kindOf(f) + "|spp" +
                    std::to_string(f.samplesPerPixel) + "|";
    if (f.orientation)
        for (double c : *f.orientation) k += std::to_string(std::llround(c * 1000)) + ",";
    else
        k += "no-orientation";
    return k;
}

std::string describeKey(const FrameHeader& f) {
    std::string r = std::to_string(f.columns) + "x" + std::to_string(f.rows);
    const std::string kind = kindOf(f);
    if (kind == "localizer") r += ", ImageType LOCALIZER";
    if (kind == "secondary_capture") r += ", secondary capture";
    if (!f.orientation) r += ", no ImageOrientationPatient";
    return r;
}

using PosKey = std::array<long long, 3>;
PosKey positionKey(const FrameHeader& f) {
    if (!f.position) return {0, 0, 0};
    return {std::llround((*f.position)[0] * 100), std::llround((*f.position)[1] * 100), std::llround((*f.position)[2] * 100)};
}

bool hasDuplicatePositions(const std::vector<FrameHeader>& frames) {
    std::set<PosKey> seen;
    for (const auto& f : frames) {
        if (!f.position) continue;
        if (!seen.insert(positionKey(f)).second) return true;
    }
    return false;
}

// Splits a stack with repeated positions: by temporal position, then acquisition number, then by
// order of appearance (the n-th frame at a position goes to stack n).
std::vector<std::pair<std::string, std::vector<FrameHeader>>> splitByPositions(std::vector<FrameHeader> frames) {
    std::vector<std::pair<std::string, std::vector<FrameHeader>>> out;
    if (!hasDuplicatePositions(frames)) {
        out.emplace_back("", std::move(frames));
        return out;
    }
    for (const auto& [name, field] : {std::pair<std::string, int FrameHeader::*>{"temporal position", &FrameHeader::temporalPosition},
                                      std::pair<std::string, int FrameHeader::*>{"AcquisitionNumber", &FrameHeader::acquisitionNumber}}) {
        std::map<int, std::vector<FrameHeader>> by;
        for (const auto& f : frames) by[f.*field].push_back(f);
        if (by.size() < 2) continue;
        bool clean = true;
        for (const auto& [v, part] : by) clean = clean && !hasDuplicatePositions(part);
        if (!clean) continue;
        for (auto& [v, part] : by) out.emplace_back(name + " " + std::to_string(v), std::move(part));
        return out;
    }
    std::map<PosKey, int> seen;
    std::map<int, std::vector<FrameHeader>> by;
    for (const auto& f : frames) by[seen[positionKey(f)]++].push_back(f);
    for (auto& [n, part] : by) out.emplace_back("repeated positions (copy " + std::to_string(n + 1) + ")", std::move(part));
    return out;
}

void describe(SeriesInfo& s) {
    const FrameHeader& f = s.frames.front();
    s.studyUid = f.studyUid;
    s.modality = f.modality;
    s.description = f.description;
    s.number = f.seriesNumber;
    s.patientName = f.patientName;
    s.patientId = f.patientId;
    s.kind = kindOf(f);
    s.geometry = sortAndMeasureStack(s.frames);
    s.slices = static_cast<int>(s.frames.size());
    if (s.kind == "volume" && s.slices == 1) s.kind = "single_image";
    s.dims = {f.columns, f.rows, s.slices};
    s.spacing_mm = {s.geometry.columnSpacing, s.geometry.rowSpacing,
                    s.slices > 1 ? s.geometry.sliceSpacing : f.sliceThickness.value_or(0.0)};
    std::set<std::string> ts, warn;
    for (const auto& fr : s.frames) {
        ts.insert(fr.transferSyntax);
        for (const auto& w : fr.warnings) warn.insert(w);
    }
    s.transferSyntaxes.assign(ts.begin(), ts.end());
    for (const auto& w : warn) s.warnings.push_back(w);
    if (!f.pixelSpacing) s.warnings.push_back("no PixelSpacing: 1 mm assumed");
    else if (!((*f.pixelSpacing)[0] > 0 && (*f.pixelSpacing)[1] > 0))
        s.warnings.push_back("PixelSpacing " + std::to_string((*f.pixelSpacing)[0]) + "\\" + std::to_string((*f.pixelSpacing)[1]) +
                             " is not positive: 1 mm assumed");
    if (!s.geometry.hasGeometry)
        s.warnings.push_back(s.slices > 1 ? "frames lack ImagePositionPatient/ImageOrientationPatient: cannot be stacked"
                                          : "no ImagePositionPatient/ImageOrientationPatient: identity geometry assumed");
    if (s.kind == "volume")
        for (const auto& n : s.geometry.gapNotes) s.warnings.push_back("non-uniform spacing: " + n);
    if (s.geometry.tilted)
        s.warnings.push_back("gantry tilt " + std::to_string(s.geometry.tiltDeg).substr(0, 5) + "° (sheared stack)");
    if (s.kind == "volume" && s.slices > 1 && s.geometry.hasGeometry && !(s.geometry.sliceSpacing > 0))
        s.warnings.push_back("zero slice spacing: frames share one position");
    for (const auto& fr : s.frames)
        if (!fr.encapsulated && fr.pixelDataBytes > 0 && fr.pixelDataBytes < fr.expectedPixelBytes()) {
            s.warnings.push_back("'" + fr.path + "': PixelData has " + std::to_string(fr.pixelDataBytes) + " bytes, Rows×Columns needs " +
                                 std::to_string(fr.expectedPixelBytes()));
            break;
        }
}

}  // namespace

ScanReport groupSeries(std::vector<FrameHeader> frames) {
    ScanReport r;
    // Duplicates: identical SOP Instance UID and frame number (the same image copied twice).
    std::map<std::string, int> dupBySeries;
    {
        std::set<std::pair<std::string, int>> seen;
        std::vector<FrameHeader> unique;
        for (auto& f : frames) {
            const std::string id = f.sopInstanceUid.empty() ? "file:" + f.path : f.sopInstanceUid;
            if (!seen.insert({id, f.frame}).second) {
                if (f.frame == 0) {
                    ++r.duplicateInstances;
                    dupBySeries[f.seriesUid]++;
                }
                continue;
            }
            unique.push_back(std::move(f));
        }
        frames = std::move(unique);
    }
    std::map<std::string, std::map<std::string, std::vector<FrameHeader>>> bySeries;
    for (auto& f : frames) bySeries[f.seriesUid][stackKey(f)].push_back(std::move(f));
    for (auto& [uid, stacks] : bySeries) {
        std::vector<std::pair<std::string, std::vector<FrameHeader>>> parts;
        for (auto& [key, part] : stacks) {
            const std::string what = describeKey(part.front());
            // Only image stacks are split by position; localizers and screenshots are listed as they are.
            auto split = kindOf(part.front()) == "volume" ? splitByPositions(std::move(part))
                                                          : std::vector<std::pair<std::string, std::vector<FrameHeader>>>{{"", std::move(part)}};
            for (auto& [why, p] : split)
                parts.emplace_back(stacks.size() > 1 ? (why.empty() ? what : what + ", " + why) : why, std::move(p));
        }
        // Largest stack first, so "the series" by UID is its main volume.
        std::stable_sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
        int index = parts.size() > 1 ? 1 : 0;
        for (auto& [why, p] : parts) {
            SeriesInfo s;
            s.uid = uid;
            s.stack = index ? index++ : 0;
            s.splitReason = why;
            s.frames = std::move(p);
            describe(s);
            if (uid.empty()) s.warnings.push_back("no SeriesInstanceUID");
            if (dupBySeries.count(uid) && s.stack <= 1)
                s.warnings.push_back(std::to_string(dupBySeries[uid]) + " duplicate instance(s) (same SOP Instance UID) ignored");
            r.series.push_back(std::move(s));
        }
    }
    std::stable_sort(r.series.begin(), r.series.end(), [](const SeriesInfo& a, const SeriesInfo& b) {
        return std::tie(a.number, a.uid, a.stack) < std::tie(b.number, b.uid, b.stack);
    });
    return r;
}

ScanReport scanSeries(const std::filesystem::path& path, const ProgressCallback& progress) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError("DICOM input '" + path.string() + "' does not exist");
    std::vector<fs::path> files;
    std::vector<std::string> warnings;
    std::set<fs::path> seen;
    const auto addDicomdir = [&](const fs::path& dir) {
        auto d = readDicomdir(dir);
        for (auto& w : d.refused) warnings.push_back(w);
        for (auto& f : d.files)
            if (seen.insert(fs::weakly_canonical(f, ec)).second) files.push_back(f);
    };
    if (fs::is_directory(path, ec)) {
        std::vector<fs::path> all;
        for (auto it = fs::recursive_directory_iterator(path, fs::directory_options::skip_permission_denied, ec);
             it != fs::recursive_directory_iterator(); it.increment(ec)) {
            if (ec) break;
            // hdrvr's own marker of a complete output set is not an image of the study.
            if (it->is_regular_file(ec) && it->path().filename() != OutputSet::kMarker) all.push_back(it->path());
        }
        std::sort(all.begin(), all.end());
        for (const auto& f : all) {
            std::string name = f.filename().string();
            std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
            if (name == "DICOMDIR") addDicomdir(f);
        }
        for (const auto& f : all)
            if (seen.insert(fs::weakly_canonical(f, ec)).second) files.push_back(f);
    } else {
        std::string name = path.filename().string();
        std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
        if (name == "DICOMDIR" || readFrameHeaders(path).isDicomdir) addDicomdir(path);
        else files.push_back(path);
    }

    std::vector<HeaderRead> reads(files.size());
    std::atomic<bool> cancelled{false};
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(files.size());
    const std::ptrdiff_t batch = std::max<std::ptrdiff_t>(64, 16 * static_cast<std::ptrdiff_t>(workerCount()));
    for (std::ptrdiff_t b = 0; b < n; b += batch) {
        const std::ptrdiff_t e = std::min(n, b + batch);
        parallelFor(b, e, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
            for (std::ptrdiff_t i = lo; i < hi; ++i) {
                try {
                    reads[i] = readFrameHeaders(files[i]);
                } catch (const std::exception& ex) {
                    reads[i].error = ex.what();
                }
            }
        });
        if (progress && !progress("scan", e, n, "files")) cancelled = true;
        if (cancelled) throw Cancelled();
    }
    std::vector<FrameHeader> frames;
    ScanReport skippedOnly;
    for (size_t i = 0; i < reads.size(); ++i) {
        auto& rd = reads[i];
        if (rd.isDicomdir) continue;
        if (!rd.isDicom) {
            skippedOnly.skipped.push_back({files[i].string(), rd.error.empty() ? "not DICOM" : rd.error});
            continue;
        }
        if (rd.frames.empty() && !rd.error.empty()) {
            skippedOnly.skipped.push_back({files[i].string(), rd.error});
            continue;
        }
        if (rd.frames.empty()) {
            skippedOnly.skipped.push_back({files[i].string(), "DICOM without pixel data"});
            continue;
        }
        for (auto& f : rd.frames) frames.push_back(std::move(f));
    }
    ScanReport r = groupSeries(std::move(frames));
    r.filesSeen = static_cast<int>(files.size());
    r.skipped = std::move(skippedOnly.skipped);
    r.skippedFiles = static_cast<int>(r.skipped.size());
    for (auto& w : warnings) r.warnings.push_back(std::move(w));
    return r;
}

namespace {

bool pixelDataComplete(const SeriesInfo& s) {
    return std::none_of(s.frames.begin(), s.frames.end(), [](const FrameHeader& f) {
        return !f.encapsulated && f.pixelDataBytes < f.expectedPixelBytes();
    });
}

}  // namespace

const SeriesInfo* defaultSeries(const ScanReport& report) {
    const SeriesInfo* pick = nullptr;
    const auto rank = [](const SeriesInfo& s) {
        return std::tuple(pixelDataComplete(s), s.kind == "volume", s.modality == "CT", double(s.dims[0]) * s.dims[1] * s.dims[2]);
    };
    for (const auto& s : report.series)
        if (!pick || rank(s) > rank(*pick)) pick = &s;
    return pick;
}

const SeriesInfo& selectSeries(const ScanReport& report, const std::string& sel) {
    if (!sel.empty() && std::all_of(sel.begin(), sel.end(), [](unsigned char c) { return std::isdigit(c); }) && sel.size() < 6) {
        const size_t i = std::stoul(sel);
        if (i < report.series.size()) return report.series[i];
    }
    std::string uid = sel;
    int stack = -1;
    if (const auto h = sel.find('#'); h != std::string::npos) {
        uid = sel.substr(0, h);
        stack = std::atoi(sel.c_str() + h + 1);
    }
    for (const auto& s : report.series)
        if (s.uid == uid && (stack < 0 || s.stack == stack)) return s;
    std::string valid;
    for (size_t i = 0; i < report.series.size(); ++i)
        valid += (i ? ", " : "") + std::to_string(i) + " = " + report.series[i].uid +
                 (report.series[i].stack ? "#" + std::to_string(report.series[i].stack) : "");
    throw InputError("series '" + sel + "' not found; valid: " + (valid.empty() ? "(no series)" : valid));
}

}  // namespace hdrvr::dicom
