#pragma once
// Geometry of one stack of frames (standard library only): slice normal from ImageOrientationPatient,
// positions projected on it, spacing from positions (never SliceThickness), gantry tilt, gaps.
#include "dicom/dicom_header.h"

#include <array>
#include <string>
#include <vector>

namespace hdrvr::dicom {

using Vec3 = std::array<double, 3>;

struct StackGeometry {
    Vec3 row{1, 0, 0}, column{0, 1, 0}, normal{0, 0, 1};  // LPS direction cosines (row = along i)
    double columnSpacing = 1, rowSpacing = 1;            // mm along i and along j
    std::vector<double> along;        // position of each frame on the normal, mm, ascending
    std::vector<double> gaps;         // along[k+1] − along[k]
    double sliceSpacing = 0;          // the regular gap: the smallest gap seen at least twice (else the median)
    double meanSpacing = 0;           // (last − first) / (n − 1)
    bool uniform = true;              // every gap within 1 % (and 0.01 mm) of sliceSpacing
    std::vector<std::string> gapNotes;  // "gap 7.38 mm between slices 14 and 15 at 60.70 / 61.84 mm"
    int missingSlices = 0;            // gaps that are ≈ whole multiples (≥ 2) of sliceSpacing, counted in slices
    double tiltDeg = 0;               // angle between the stacking direction and the normal, degrees (≥ 0)
    bool tilted = false;              // tiltDeg above 0.01°
    bool hasGeometry = false;         // every frame has position and orientation
};

// Sorts frames in place by their position on the slice normal (ties keep file order) and describes
// the stack. Frames must share orientation (the scanner splits them otherwise).
StackGeometry sortAndMeasureStack(std::vector<FrameHeader>& frames);

inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace hdrvr::dicom
