#pragma once
// The camera: orthographic or perspective, orbiting the volume's centre in patient space (LPS, mm).
// Azimuth 0, elevation 0 looks from anterior (−P) towards posterior (+P) with superior up, so the
// patient's left is on the image's right (the radiological frontal view). Azimuth turns about the
// superior axis (positive: the viewer moves towards the patient's left), elevation tilts the viewer up
// towards superior. Zoom 1 fits the volume's bounding sphere into the image height.
#include "core/volume.h"

#include <array>

namespace hdrvr {

using Vec3 = std::array<double, 3>;

struct Camera {
    enum class Projection { Orthographic, Perspective };
    Projection projection = Projection::Orthographic;
    double azimuth_deg = 0, elevation_deg = 0;
    double zoom = 1;         // > 0
    double fov_deg = 30;     // perspective: vertical field of view at zoom 1
    int width = 256, height = 256;
    bool operator==(const Camera&) const = default;
};

struct Ray {
    Vec3 origin{};  // LPS mm
    Vec3 dir{};     // unit
};

class CameraRig {
public:
    // Throws InputError for a non-positive size or zoom, or a field of view outside (0, 170) degrees.
    CameraRig(const Camera& camera, const Volume& volume);
    // Ray through image position (x, y) in pixels (pixel centres at +0.5; y down).
    Ray ray(double x, double y) const;
    const Camera& camera() const { return camera_; }
    Vec3 forward() const { return forward_; }
    // Unit LPS directions of the image's +x (right) and of up (−y); with forward() a right-handed frame.
    Vec3 right() const { return right_; }
    Vec3 up() const { return up_; }
    Vec3 eye() const { return eye_; }  // LPS mm; orthographic: the plane the rays start on passes through it
    // Where patient point p (LPS mm) appears: the image position (pixels, as ray() takes them; the
    // inverse of ray()) and its depth along forward() from the eye (mm). Perspective: x and y are only
    // meaningful for depth > 0 (in front of the eye).
    struct ImagePoint {
        double x = 0, y = 0, depth = 0;
    };
    ImagePoint project(const Vec3& p) const;

private:
    Camera camera_;
    Vec3 centre_{}, forward_{}, right_{}, up_{}, eye_{};
    double radius_ = 1, halfHeight_ = 1, tanHalf_ = 0.27;
};

// The viewer's interaction steps (its 3D views share them): a left drag of (dx, dy) pixels orbits by
// half a degree per pixel (dragging right turns the volume right: the azimuth decreases; dragging
// down raises the elevation, kept within ±89°, azimuth kept in [−180, 180]); a right drag of dy pixels
// zooms by exp(−0.01·dy); a wheel turn of n notches by 1.1ⁿ; zoom kept in [0.1, 20]. resetView
// restores the default camera and keeps the image size.
void orbitByDrag(Camera& c, double dxPixels, double dyPixels);
void zoomByDrag(Camera& c, double dyPixels);
void zoomByWheel(Camera& c, double notches);
void resetView(Camera& c);

// Patient-space centre of the volume (the centre of its voxel box) and the radius of its bounding sphere.
Vec3 volumeCentre(const Volume& v);
double volumeRadius(const Volume& v);

}  // namespace hdrvr
