#include "render/camera.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace hdrvr {

namespace {
Vec3 add(Vec3 a, Vec3 b, double s = 1) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }
Vec3 scale(Vec3 a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Vec3 cross(Vec3 a, Vec3 b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalize(Vec3 a) {
    const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return scale(a, 1.0 / n);
}
}  // namespace

Vec3 volumeCentre(const Volume& v) {
    Vec3 c = v.origin_mm;
    for (int d = 0; d < 3; ++d) c = add(c, v.axis[d], v.spacing_mm[d] * (v.dims[d] - 1) * 0.5);
    return c;
}

double volumeRadius(const Volume& v) {
    double s = 0;
    for (int d = 0; d < 3; ++d) s += std::pow(v.dims[d] * v.spacing_mm[d], 2);
    return 0.5 * std::sqrt(s);
}

CameraRig::CameraRig(const Camera& camera, const Volume& volume) : camera_(camera) {
    if (camera.width < 1 || camera.height < 1 || camera.width > 16384 || camera.height > 16384)
        throw InputError("camera: image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                         " pixels; expected 1 … 16384 each");
    if (!(camera.zoom > 0) || !std::isfinite(camera.zoom))
        throw InputError("camera: zoom " + std::to_string(camera.zoom) + "; expected a finite value > 0");
    if (!(camera.fov_deg > 0 && camera.fov_deg < 170))
        throw InputError("camera: field of view " + std::to_string(camera.fov_deg) + " degrees; expected (0, 170)");
    if (!std::isfinite(camera.azimuth_deg) || !std::isfinite(camera.elevation_deg))
        throw InputError("camera: azimuth/elevation must be finite degrees");
    constexpr double deg = std::numbers::pi / 180.0;
    const double az = camera.azimuth_deg * deg, el = camera.elevation_deg * deg;
    // Towards the eye at azimuth 0: anterior (−y in LPS); rotated about superior (+z) by azimuth.
    const Vec3 horiz{std::sin(az), -std::cos(az), 0.0};
    const Vec3 sup{0, 0, 1};
    const Vec3 toEye = add(scale(horiz, std::cos(el)), sup, std::sin(el));
    up_ = add(scale(horiz, -std::sin(el)), sup, std::cos(el));
    forward_ = normalize(scale(toEye, -1));
    right_ = normalize(cross(forward_, up_));
    up_ = cross(right_, forward_);
    centre_ = volumeCentre(volume);
    radius_ = volumeRadius(volume);
    if (camera.projection == Camera::Projection::Orthographic) {
        halfHeight_ = radius_ / camera.zoom;
        eye_ = add(centre_, toEye, 2 * radius_);
    } else {
        const double half = camera.fov_deg * 0.5 * deg;
        tanHalf_ = std::tan(half) / camera.zoom;
        eye_ = add(centre_, toEye, radius_ / std::sin(half));
    }
}

Ray CameraRig::ray(double x, double y) const {
    const double aspect = double(camera_.width) / camera_.height;
    const double u = (2.0 * x / camera_.width - 1.0) * aspect;
    const double v = 1.0 - 2.0 * y / camera_.height;
    Ray r;
    if (camera_.projection == Camera::Projection::Orthographic) {
        r.origin = add(add(eye_, right_, u * halfHeight_), up_, v * halfHeight_);
        r.dir = forward_;
    } else {
        r.origin = eye_;
        r.dir = normalize(add(add(forward_, right_, u * tanHalf_), up_, v * tanHalf_));
    }
    return r;
}

CameraRig::ImagePoint CameraRig::project(const Vec3& p) const {
    const Vec3 d = add(p, eye_, -1);
    auto dot = [](Vec3 a, Vec3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    ImagePoint q;
    q.depth = dot(d, forward_);
    // ray() maps x to u = (2x/w − 1)·aspect and y to v = 1 − 2y/h, then u, v to the offset from the
    // eye (orthographic) or to the direction's slope (perspective); undone here.
    double u = dot(d, right_), v = dot(d, up_);
    const double scale = camera_.projection == Camera::Projection::Orthographic ? halfHeight_ : q.depth * tanHalf_;
    if (scale != 0) {
        u /= scale;
        v /= scale;
    }
    const double aspect = double(camera_.width) / camera_.height;
    q.x = (u / aspect + 1.0) * 0.5 * camera_.width;
    q.y = (1.0 - v) * 0.5 * camera_.height;
    return q;
}

void orbitByDrag(Camera& c, double dx, double dy) {
    c.azimuth_deg = std::remainder(c.azimuth_deg - 0.5 * dx, 360.0);
    c.elevation_deg = std::clamp(c.elevation_deg + 0.5 * dy, -89.0, 89.0);
}

void zoomByDrag(Camera& c, double dy) { c.zoom = std::clamp(c.zoom * std::exp(-0.01 * dy), 0.1, 20.0); }

void zoomByWheel(Camera& c, double notches) { c.zoom = std::clamp(c.zoom * std::pow(1.1, notches), 0.1, 20.0); }

void resetView(Camera& c) {
    const int w = c.width, h = c.height;
    c = Camera{};
    c.width = w;
    c.height = h;
}

}  // namespace hdrvr
