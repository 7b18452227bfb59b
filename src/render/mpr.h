#pragma once
// Multiplanar reformation: the axial, coronal and sagittal planes of a volume resampled in patient
// space (LPS, mm) from its direction cosines, never in voxel order, so that a series stacked
// superior → inferior, acquired coronal, sagittal or oblique, or with flipped rows or columns is shown
// the same way as a plain axial stack. The one orientation model of the CLI (`hdrvr slices`) and the
// viewer's slice views. Standard library only.
//
// Display conventions (radiological, the default, as in common PACS viewers):
//   axial     seen from the feet: anterior up, the patient's right on the viewer's left;
//   coronal   seen from the front: superior up, the patient's right on the viewer's left;
//   sagittal  seen from the patient's left: superior up, anterior on the viewer's left.
// The neurological convention mirrors axial and coronal left–right (the patient's right on the
// viewer's right, axial seen from the head, coronal from behind); sagittal is the same in both.
#include "hdr/plot/plot.h"
#include "render/camera.h"
#include "core/volume.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

enum class SlicePlane { Axial, Coronal, Sagittal };
const char* toString(SlicePlane p);  // "axial", "coronal", "sagittal"
enum class SliceConvention { Radiological, Neurological };
const char* toString(SliceConvention c);  // "radiological", "neurological"

// The letters of a patient direction (a unit LPS vector): L/R, P/A, S/I for each component of at
// least kOrientationLetterMin in magnitude, largest first, so an oblique direction gets its dominant
// letters ("AL" for 30° from anterior towards the patient's left), as common PACS viewers label
// oblique images. Empty for a zero vector.
inline constexpr double kOrientationLetterMin = 0.25;  // about 15° off the plane of the other axes
std::string orientationLabel(const Vec3& direction);

// A plane's display frame (the conventions above): unit LPS directions of the image's +x and +y (y
// down) and its stacking direction (axial +S, coronal +P, sagittal +L).
struct PlaneFrame {
    Vec3 right{}, down{}, normal{};
};
PlaneFrame planeFrame(SlicePlane p, SliceConvention c = SliceConvention::Radiological);

struct EdgeLabels {
    std::string top, bottom, left, right;
};

struct SliceGeometry {
    SlicePlane plane = SlicePlane::Axial;
    SliceConvention convention = SliceConvention::Radiological;
    int width = 0, height = 0;  // pixels
    double pixel_mm = 1;        // square pixels
    Vec3 centre_lps{};          // patient position of the image centre (mm)
    Vec3 right{}, down{};       // unit LPS directions of the image's +x and +y (y down)
    Vec3 normal{};              // the plane's stacking direction: axial +S, coronal +P, sagittal +L
    EdgeLabels labels;          // the letters of −down, down, −right, right

    // Patient position (mm) of image position (x, y) in pixels (pixel centres at +0.5).
    Vec3 patientPoint(double x, double y) const;
    // Image position (pixels) of the projection of patient point p onto the plane.
    std::array<double, 2> imagePoint(const Vec3& p) const;
};

struct SliceOptions {
    SliceConvention convention = SliceConvention::Radiological;
    // 0: pixels at the volume's finest spacing; else the longer image side gets this many pixels.
    int size = 0;
};

// The plane through patient point `at_lps` (mm): it covers the whole projection of the volume's voxel
// box, centred on the volume, at square pixels. Throws InputError for an empty volume, a non-finite
// point, a size outside 0…8192 or an image that would exceed 8192 pixels a side.
SliceGeometry sliceGeometry(const Volume& v, SlicePlane plane, const Vec3& at_lps, const SliceOptions& options = {});

struct SliceImage {
    SliceGeometry geometry;
    std::vector<float> values;          // width·height, the volume's units, row-major
    std::vector<std::uint8_t> inside;   // 1 where the pixel's centre lies in the volume (and is not padding)
};

// Trilinear interpolation of the voxel values at each pixel centre; padding voxels are left out of
// the interpolation (a pixel whose neighbours are all padding is outside).
SliceImage resampleSlice(const Volume& v, const SliceGeometry& g);

// The value at patient point p (mm), interpolated as resampleSlice does (trilinear, padding left out):
// the viewer's cursor readout and `hdrvr measure`'s probe. Empty outside the voxel box, at a
// non-finite point, or where every neighbouring voxel is padding. Throws InputError for an empty volume.
std::optional<double> sampleVolume(const Volume& v, const Vec3& p);

// The colour of a plane's reference line where the other views draw it, as 3D Slicer colours its
// slice views: axial red, sagittal yellow, coronal green.
Rgb8 planeColour(SlicePlane p);
// Where the other two planes through patient point `at` cross the slice `g`: a vertical line at image
// x = position_px or a horizontal one at y = position_px (pixels, the image's own frame).
struct ReferenceLine {
    SlicePlane plane = SlicePlane::Axial;
    bool vertical = false;
    double position_px = 0;
};
std::array<ReferenceLine, 2> referenceLines(const SliceGeometry& g, const Vec3& at);

// Window and level in the volume's units (HU where values_hu, stored units otherwise).
struct SliceWindow {
    double window = 400;
    double level = 40;
};
// Grey = clamp((value − (L − W/2)) / W)·255 truncated; 0 outside the volume. W is taken as at least 1e-6.
std::vector<std::uint8_t> windowSlice(const SliceImage& s, SliceWindow w);
// Soft tissue (W 400, L 40) for HU data, else the range of the non-padding values.
SliceWindow defaultSliceWindow(const Volume& v);
// "HU" where the importer's modality LUT gave HU, "stored units" otherwise.
const char* sliceValueUnit(const Volume& v);

// Slices of one plane across the volume: positions centre·normal + (i − (count−1)/2)·step_mm along the
// plane's normal, step_mm the spacing of the volume axis closest to the normal (one voxel per slice).
struct SliceStack {
    int count = 1;
    double step_mm = 1;
    Vec3 normal{};
};
SliceStack sliceStack(const Volume& v, SlicePlane plane);
// The patient point on slice `index` (clamped to the stack) nearest to `through`.
Vec3 slicePoint(const Volume& v, SlicePlane plane, int index, const Vec3& through);
// The slice index nearest to patient point p.
int sliceIndexAt(const Volume& v, SlicePlane plane, const Vec3& p);

// The greyscale slice with its edge labels burnt in, in a black margin around the image (so no letter
// covers anatomy): RGB, the image at (margin_x, margin_y). With `crosshair`, the reference lines of
// the other two planes through `at_lps` (referenceLines), one pixel wide, each in its planeColour.
struct LabelledSlice {
    int width = 0, height = 0, margin_x = 0, margin_y = 0;
    std::vector<std::uint8_t> rgb;
};
LabelledSlice labelSlice(const std::vector<std::uint8_t>& grey, const SliceGeometry& g, bool crosshair = false,
                         const Vec3& at_lps = {});

// The 3D view's orientation marker: where the six patient directions L, R, P, A, S, I point on the
// screen for a camera (the same frame CameraRig uses). x right, y down, unit length; depth > 0 is
// towards the viewer.
struct MarkerAxis {
    char letter = 'L';
    Vec3 lps{};
    double x = 0, y = 0, depth = 0;
};
std::array<MarkerAxis, 6> orientationMarker(const Camera& camera);

}  // namespace hdrvr
