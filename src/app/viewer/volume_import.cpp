#include "app/viewer/volume_import.h"

#include "core/error.h"
#include "render/raw_volume.h"

#include <algorithm>

namespace hdrvr::viewer {
namespace fs = std::filesystem;

namespace {
struct RawNative {
    bool stanford = false;
    RawVolumeSpec spec;
};

}  // namespace

ScanResult scanForSeries(const fs::path& path, const ProgressCallback& progress) {
    ScanResult out;
    out.path = path;
    const std::string text = path.string();
    // A raw spec "FILE:WxHxD:TYPE" names a file that exists only without the suffix.
    if (!fs::exists(path) && text.find(':') != std::string::npos) {
        const RawVolumeSpec spec = parseRawVolumeSpec(text);
        auto native = std::make_shared<RawNative>();
        native->spec = spec;
        SeriesEntry e;
        e.label = spec.file.filename().string();
        e.kind = "raw";
        e.dims = spec.dims;
        e.spacing_mm = spec.spacing_mm;
        e.slices = spec.dims[2];
        out.series.push_back(e);
        out.filesSeen = 1;
        out.native = native;
        return out;
    }
    if (!fs::exists(path)) throw InputError("import: '" + text + "' does not exist (expected a folder, DICOMDIR or file)");
    if (fs::is_directory(path) && isStanfordCtHeadFolder(path)) {
        auto native = std::make_shared<RawNative>();
        native->stanford = true;
        SeriesEntry e;
        e.label = path.filename().string();
        e.kind = "raw";
        e.description = "Stanford CT head (raw 16-bit slices)";
        int n = 0;
        for (const auto& f : fs::directory_iterator(path))
            if (f.path().filename().string().rfind("CThead.", 0) == 0) ++n;
        e.dims = {256, 256, n};
        e.spacing_mm = {1, 1, 2};
        e.slices = n;
        out.series.push_back(e);
        out.filesSeen = n;
        out.native = native;
        return out;
    }
    if (!detail::dicomScan(path, progress, out))
        out.warnings.push_back("this build has no DICOM importer: only raw volumes (Stanford CT head folder, "
                               "FILE:WxHxD:TYPE) can be opened");
    return out;
}

LoadedSeries loadScannedSeries(const ScanResult& scan, int index, const ProgressCallback& progress) {
    if (index < 0 || index >= int(scan.series.size()))
        throw InputError("import: series index " + std::to_string(index) + " is not in 0.." +
                         std::to_string(int(scan.series.size()) - 1));
    if (scan.series[index].kind == "raw") {
        const auto* raw = static_cast<const RawNative*>(scan.native.get());
        if (progress && !progress(0.0, "load")) throw Cancelled();
        LoadedSeries out;
        out.volume = std::make_shared<Volume>(raw->stanford ? readStanfordCtHead(scan.path) : readRawVolume(raw->spec));
        if (out.volume->description.empty()) out.volume->description = scan.series[index].description;
        out.label = scan.series[index].label;
        if (progress) progress(1.0, "load");
        return out;
    }
    LoadedSeries out = detail::dicomLoad(scan, index, progress);
    // What the series browser listed (the scanner's gantry tilt, spacing, split warnings, the folder's
    // own) travels with the volume, before the loader's, so the viewer can show all of them even when
    // a single series loads without the browser being looked at.
    std::vector<std::string> all = scan.series[index].warnings;
    all.insert(all.end(), scan.warnings.begin(), scan.warnings.end());
    for (auto& w : out.warnings)
        if (std::find(all.begin(), all.end(), w) == all.end()) all.push_back(std::move(w));
    out.warnings = std::move(all);
    return out;
}

LoadedSeries defaultVolume() { return detail::dicomDefault(); }

}  // namespace hdrvr::viewer
