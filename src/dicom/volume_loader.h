#pragma once
// VolumeLoader: one SeriesInfo → Volume in HU (float) with LPS geometry in mm. Decodes files in
// parallel (each thread its own DcmFileFormat), applies RescaleSlope/Intercept per frame, masks
// BitsStored and sign-extends, resamples non-uniform and gantry-tilted stacks onto a regular
// orthogonal grid (linear along the normal, like dcm2niix's tilt correction), and says so in the report.
#include "dicom/series_scanner.h"
#include "core/progress.h"
#include "core/volume.h"

#include <optional>
#include <string>
#include <vector>

namespace hdrvr::dicom {

struct LoadOptions {
    bool correctTilt = true;        // resample a sheared stack onto an orthogonal grid
    bool resampleUniform = true;    // resample non-uniform spacing / missing slices onto a regular grid
    unsigned long long maxVoxels = 1ull << 31;  // refuse larger volumes before allocating (8 GiB of float)
    ProgressCallback progress;      // "decode" then "resample"; false cancels (throws hdrvr::Cancelled)
};

struct LoadReport {
    std::vector<std::string> warnings;
    double gantryTiltDeg = 0;        // measured from the positions (0 when not tilted)
    std::optional<double> headerGantryTiltDeg;  // GantryDetectorTilt as written, if any
    bool tiltCorrected = false;
    bool resampled = false;          // onto a uniform grid along the normal
    int sourceSlices = 0;
    std::vector<double> sourcePositions_mm;  // on the slice normal, ascending
    float huMin = 0, huMax = 0;
    long long fillVoxels = 0;        // voxels outside every source slice after resampling (set to huMin)
    std::vector<std::string> transferSyntaxes;
};

struct LoadedVolume {
    Volume volume;
    LoadReport report;
};

// Throws hdrvr::InputError naming the file and the problem (undecodable transfer syntax, pixel data
// shorter than Rows×Columns, frames of different size, a stack without positions, a size over
// maxVoxels with the figure), hdrvr::Cancelled when progress returns false.
LoadedVolume loadSeries(const SeriesInfo& series, const LoadOptions& options = {});

// Stored value → number: mask to BitsStored below HighBit, sign-extend when PixelRepresentation is 1
// (PS3.5 §8.1.1). `word` holds the BitsAllocated-bit sample.
inline long long storedValue(unsigned long long word, int bitsStored, int highBit, int pixelRepresentation) {
    const int shift = highBit + 1 - bitsStored;
    const unsigned long long mask = bitsStored >= 64 ? ~0ull : ((1ull << bitsStored) - 1);
    const unsigned long long v = (word >> shift) & mask;
    if (pixelRepresentation == 1 && bitsStored < 64 && (v >> (bitsStored - 1)) & 1ull)
        return static_cast<long long>(v) - static_cast<long long>(1ull << bitsStored);
    return static_cast<long long>(v);
}

}  // namespace hdrvr::dicom
