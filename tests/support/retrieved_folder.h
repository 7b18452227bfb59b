#pragma once
// What the PACS tests look at in a folder of instances: an attribute of a file, the files in name
// order, and the volume the importer makes of the folder's CT series (the bit-identity check).
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr::test {

// The value of `key` in the file's dataset (or, with `meta`, its file meta information).
inline std::string tagOf(const std::filesystem::path& file, const DcmTagKey& key, bool meta = false) {
    DcmFileFormat ff;
    EXPECT_TRUE(ff.loadFile(file.c_str()).good()) << file;
    OFString v;
    (meta ? static_cast<DcmItem*>(ff.getMetaInfo()) : ff.getDataset())->findAndGetOFString(key, v);
    return v.c_str();
}

inline std::vector<std::filesystem::path> filesIn(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

// The voxels (HU) the importer makes of the first CT series in `dir`.
inline std::vector<float> ctVolumeOf(const std::filesystem::path& dir) {
    const auto scan = hdrvr::dicom::scanSeries(dir);
    for (const auto& s : scan.series)
        if (s.modality == "CT" && s.slices > 1) return hdrvr::dicom::loadSeries(s).volume.hu;
    ADD_FAILURE() << "no CT series in " << dir;
    return {};
}

}  // namespace hdrvr::test
