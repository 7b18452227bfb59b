#include "render/mpr.h"

#include "core/error.h"
#include "hdr/plot/plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hdrvr {

namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 axpy(const Vec3& a, const Vec3& b, double s) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }
Vec3 neg(const Vec3& a) { return {-a[0], -a[1], -a[2]}; }

constexpr int kMaxSide = 8192;

// The eight corners of the voxel box (voxel centres ± half a voxel), in LPS.
std::array<Vec3, 8> boxCorners(const Volume& v) {
    std::array<Vec3, 8> out{};
    for (int c = 0; c < 8; ++c) {
        Vec3 p = v.origin_mm;
        for (int d = 0; d < 3; ++d) {
            const double u = (c >> d) & 1 ? v.dims[d] - 0.5 : -0.5;
            p = axpy(p, v.axis[d], u * v.spacing_mm[d]);
        }
        out[c] = p;
    }
    return out;
}

double halfExtent(const Volume& v, const Vec3& centre, const Vec3& dir) {
    double h = 0;
    for (const Vec3& c : boxCorners(v)) h = std::max(h, std::abs(dot(axpy(c, centre, -1), dir)));
    return h;
}

void requireVolume(const Volume& v, const char* what) {
    if (v.voxelCount() == 0 || v.hu.size() != v.voxelCount())
        throw InputError(std::string(what) + ": the volume is empty or its values do not match its " +
                         std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" + std::to_string(v.dims[2]) +
                         " dims");
}

// Trilinear interpolation at voxel coordinates u (voxel centres at integers), inside the voxel box
// (checked by the caller); padding voxels are left out. False where every neighbour is padding.
bool interpolateVoxels(const Volume& v, const std::array<double, 3>& u, double& value) {
    std::array<int, 3> i0{};
    std::array<double, 3> f{};
    for (int d = 0; d < 3; ++d) {
        const double c = std::clamp(u[d], 0.0, double(v.dims[d] - 1));
        i0[d] = std::min(int(c), std::max(0, v.dims[d] - 2));
        f[d] = v.dims[d] > 1 ? c - i0[d] : 0.0;
    }
    double sum = 0, wsum = 0;
    for (int c = 0; c < 8; ++c) {
        std::array<int, 3> i{};
        double w = 1;
        for (int d = 0; d < 3; ++d) {
            const int hi = (c >> d) & 1;
            i[d] = std::min(i0[d] + hi, v.dims[d] - 1);
            w *= hi ? f[d] : 1 - f[d];
        }
        if (w <= 0) continue;
        const float val = v.at(i[0], i[1], i[2]);
        if (v.isPadding(val)) continue;
        sum += w * val;
        wsum += w;
    }
    if (wsum <= 1e-9) return false;
    value = sum / wsum;
    return true;
}

}  // namespace

const char* toString(SlicePlane p) {
    switch (p) {
    case SlicePlane::Axial: return "axial";
    case SlicePlane::Coronal: return "coronal";
    case SlicePlane::Sagittal: return "sagittal";
    }
    return "?";
}

PlaneFrame planeFrame(SlicePlane p, SliceConvention c) {
    const double lr = c == SliceConvention::Radiological ? 1 : -1;  // radiological: +x is the patient's left
    switch (p) {
    case SlicePlane::Axial: return {{lr, 0, 0}, {0, 1, 0}, {0, 0, 1}};      // anterior (−y) up
    case SlicePlane::Coronal: return {{lr, 0, 0}, {0, 0, -1}, {0, 1, 0}};   // superior up
    case SlicePlane::Sagittal: return {{0, 1, 0}, {0, 0, -1}, {1, 0, 0}};   // anterior on the left, superior up
    }
    return {};
}

const char* toString(SliceConvention c) { return c == SliceConvention::Radiological ? "radiological" : "neurological"; }

std::string orientationLabel(const Vec3& d) {
    // +x left, +y posterior, +z superior (DICOM PS3.3 C.7.6.2.1.1).
    const char pos[3] = {'L', 'P', 'S'}, negc[3] = {'R', 'A', 'I'};
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(d[a]) > std::abs(d[b]); });
    std::string out;
    for (int a : order)
        if (std::abs(d[a]) >= kOrientationLetterMin) out += d[a] > 0 ? pos[a] : negc[a];
    return out;
}

Vec3 SliceGeometry::patientPoint(double x, double y) const {
    return axpy(axpy(centre_lps, right, (x - 0.5 * width) * pixel_mm), down, (y - 0.5 * height) * pixel_mm);
}

std::array<double, 2> SliceGeometry::imagePoint(const Vec3& p) const {
    const Vec3 d = axpy(p, centre_lps, -1);
    return {0.5 * width + dot(d, right) / pixel_mm, 0.5 * height + dot(d, down) / pixel_mm};
}

SliceGeometry sliceGeometry(const Volume& v, SlicePlane plane, const Vec3& at, const SliceOptions& o) {
    requireVolume(v, "slice");
    if (!std::isfinite(at[0]) || !std::isfinite(at[1]) || !std::isfinite(at[2]))
        throw InputError("slice: the point the planes pass through is not finite (expected mm, LPS)");
    if (o.size < 0 || o.size > kMaxSide)
        throw InputError("slice: size " + std::to_string(o.size) + " pixels; expected 0 (finest spacing) … " +
                         std::to_string(kMaxSide));
    SliceGeometry g;
    g.plane = plane;
    g.convention = o.convention;
    const PlaneFrame f = planeFrame(plane, o.convention);
    g.right = f.right, g.down = f.down, g.normal = f.normal;
    const Vec3 c = volumeCentre(v);
    // Centred on the volume in the plane; through `at` along the normal.
    g.centre_lps = axpy(c, g.normal, dot(axpy(at, c, -1), g.normal));
    const double hr = halfExtent(v, c, g.right), hd = halfExtent(v, c, g.down);
    if (o.size > 0) {
        g.pixel_mm = 2 * std::max(hr, hd) / o.size;
    } else {
        g.pixel_mm = *std::min_element(v.spacing_mm.begin(), v.spacing_mm.end());
    }
    if (!(g.pixel_mm > 0)) throw InputError("slice: the volume's spacing is not positive");
    const double w = std::ceil(2 * hr / g.pixel_mm - 1e-6), h = std::ceil(2 * hd / g.pixel_mm - 1e-6);
    if (w > kMaxSide || h > kMaxSide)
        throw InputError("slice: the " + std::string(toString(plane)) + " plane would be " + std::to_string(long(w)) + "x" +
                         std::to_string(long(h)) + " pixels at " + std::to_string(g.pixel_mm) +
                         " mm; expected at most " + std::to_string(kMaxSide) + " a side (use a size)");
    g.width = std::max(1, int(w));
    g.height = std::max(1, int(h));
    g.labels = {orientationLabel(neg(g.down)), orientationLabel(g.down), orientationLabel(neg(g.right)),
                orientationLabel(g.right)};
    return g;
}

SliceImage resampleSlice(const Volume& v, const SliceGeometry& g) {
    requireVolume(v, "slice");
    SliceImage out;
    out.geometry = g;
    const size_t n = size_t(g.width) * g.height;
    out.values.assign(n, 0.0f);
    out.inside.assign(n, 0);
    // Voxel coordinates u_d = (p − origin)·axis_d / spacing_d are affine in the pixel position.
    std::array<double, 3> u0{}, ux{}, uy{};
    const Vec3 p0 = axpy(g.patientPoint(0.5, 0.5), v.origin_mm, -1);
    for (int d = 0; d < 3; ++d) {
        u0[d] = dot(p0, v.axis[d]) / v.spacing_mm[d];
        ux[d] = dot(g.right, v.axis[d]) * g.pixel_mm / v.spacing_mm[d];
        uy[d] = dot(g.down, v.axis[d]) * g.pixel_mm / v.spacing_mm[d];
    }
    constexpr double eps = 1e-6;
    for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
            std::array<double, 3> u{};
            bool in = true;
            for (int d = 0; d < 3; ++d) {
                u[d] = u0[d] + x * ux[d] + y * uy[d];
                in = in && u[d] >= -0.5 - eps && u[d] <= v.dims[d] - 0.5 + eps;
            }
            if (!in) continue;
            double value = 0;
            if (!interpolateVoxels(v, u, value)) continue;
            const size_t k = size_t(y) * g.width + x;
            out.values[k] = static_cast<float>(value);
            out.inside[k] = 1;
        }
    return out;
}

std::optional<double> sampleVolume(const Volume& v, const Vec3& p) {
    requireVolume(v, "value probe");
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return std::nullopt;
    const Vec3 d = axpy(p, v.origin_mm, -1);
    std::array<double, 3> u{};
    constexpr double eps = 1e-6;
    for (int a = 0; a < 3; ++a) {
        u[a] = dot(d, v.axis[a]) / v.spacing_mm[a];
        if (!(u[a] >= -0.5 - eps && u[a] <= v.dims[a] - 0.5 + eps)) return std::nullopt;
    }
    double value = 0;
    if (!interpolateVoxels(v, u, value)) return std::nullopt;
    return value;
}

Rgb8 planeColour(SlicePlane p) {
    switch (p) {
    case SlicePlane::Axial: return {230, 60, 50};
    case SlicePlane::Sagittal: return {235, 215, 50};
    case SlicePlane::Coronal: return {70, 200, 70};
    }
    return {255, 255, 255};
}

std::array<ReferenceLine, 2> referenceLines(const SliceGeometry& g, const Vec3& at) {
    std::array<ReferenceLine, 2> out{};
    size_t n = 0;
    const auto ip = g.imagePoint(at);
    for (const SlicePlane q : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal}) {
        if (q == g.plane) continue;
        // The other plane meets this one in a line across the image; it is constant along the image
        // axis its normal is most nearly perpendicular to (exactly, for these orthogonal planes).
        const Vec3 nq = planeFrame(q).normal;
        const bool vertical = std::abs(dot(nq, g.right)) >= std::abs(dot(nq, g.down));
        out[n++] = {q, vertical, vertical ? ip[0] : ip[1]};
    }
    return out;
}

std::vector<std::uint8_t> windowSlice(const SliceImage& s, SliceWindow w) {
    std::vector<std::uint8_t> grey(s.values.size(), 0);
    const double lo = w.level - w.window / 2, width = std::max(w.window, 1e-6);
    for (size_t k = 0; k < grey.size(); ++k)
        if (s.inside[k])
            grey[k] = static_cast<std::uint8_t>(std::clamp((double(s.values[k]) - lo) * 255.0 / width, 0.0, 255.0));
    return grey;
}

SliceWindow defaultSliceWindow(const Volume& v) {
    if (v.values_hu) return {400, 40};
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (float x : v.hu)
        if (!v.isPadding(x) && std::isfinite(x)) lo = std::min(lo, double(x)), hi = std::max(hi, double(x));
    if (!(hi >= lo)) return {1, 0};
    return {std::max(1.0, hi - lo), 0.5 * (hi + lo)};
}

const char* sliceValueUnit(const Volume& v) { return v.values_hu ? "HU" : "stored units"; }

SliceStack sliceStack(const Volume& v, SlicePlane plane) {
    requireVolume(v, "slice");
    SliceStack s;
    s.normal = planeFrame(plane).normal;
    int best = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(dot(v.axis[a], s.normal)) > std::abs(dot(v.axis[best], s.normal))) best = a;
    s.step_mm = v.spacing_mm[best];
    // Voxel-centre extent along the normal (dims − 1 steps for an aligned volume).
    double h = 0;
    for (int c = 0; c < 8; ++c) {
        Vec3 off{0, 0, 0};
        for (int a = 0; a < 3; ++a)
            off = axpy(off, v.axis[a], ((c >> a) & 1 ? 0.5 : -0.5) * (v.dims[a] - 1) * v.spacing_mm[a]);
        h = std::max(h, std::abs(dot(off, s.normal)));
    }
    s.count = std::max(1, int(std::floor(2 * h / s.step_mm + 1e-6)) + 1);
    return s;
}

Vec3 slicePoint(const Volume& v, SlicePlane plane, int index, const Vec3& through) {
    const SliceStack s = sliceStack(v, plane);
    index = std::clamp(index, 0, s.count - 1);
    const Vec3 c = volumeCentre(v);
    const double want = dot(c, s.normal) + (index - 0.5 * (s.count - 1)) * s.step_mm;
    return axpy(through, s.normal, want - dot(through, s.normal));
}

int sliceIndexAt(const Volume& v, SlicePlane plane, const Vec3& p) {
    const SliceStack s = sliceStack(v, plane);
    const double off = dot(axpy(p, volumeCentre(v), -1), s.normal) / s.step_mm + 0.5 * (s.count - 1);
    return std::clamp(int(std::lround(off)), 0, s.count - 1);
}

LabelledSlice labelSlice(const std::vector<std::uint8_t>& grey, const SliceGeometry& g, bool crosshair, const Vec3& at) {
    if (grey.size() != size_t(g.width) * g.height)
        throw Error("slice labels: " + std::to_string(grey.size()) + " grey pixels for a " + std::to_string(g.width) + "x" +
                    std::to_string(g.height) + " slice");
    // Letters about 1/30 of the image's longer side tall, at least twice the font's 7 pixels.
    const int scale = std::max(2, int(std::lround(std::max(g.width, g.height) / 200.0)));
    const int pad = 2 * scale;
    size_t widest = 1;
    for (const auto* s : {&g.labels.left, &g.labels.right}) widest = std::max(widest, s->size());
    LabelledSlice out;
    out.margin_x = bitmapTextWidth(std::string(widest, 'M'), scale) + 2 * pad;
    out.margin_y = bitmapTextHeight(scale) + 2 * pad;
    out.width = g.width + 2 * out.margin_x;
    out.height = g.height + 2 * out.margin_y;
    out.rgb.assign(size_t(out.width) * out.height * 3, 0);
    for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
            const std::uint8_t v = grey[size_t(y) * g.width + x];
            auto* p = &out.rgb[(size_t(y + out.margin_y) * out.width + x + out.margin_x) * 3];
            p[0] = p[1] = p[2] = v;
        }
    if (crosshair) {
        // The other two planes' reference lines, each in its plane's colour (planeColour).
        for (const ReferenceLine& line : referenceLines(g, at)) {
            const Rgb8 c = planeColour(line.plane);
            const std::uint8_t col[3] = {c.r, c.g, c.b};
            const int i = int(std::floor(line.position_px));
            if (line.vertical) {
                for (int y = 0; y < g.height && i >= 0 && i < g.width; ++y)
                    std::copy(col, col + 3, &out.rgb[(size_t(y + out.margin_y) * out.width + i + out.margin_x) * 3]);
            } else {
                for (int x = 0; x < g.width && i >= 0 && i < g.height; ++x)
                    std::copy(col, col + 3, &out.rgb[(size_t(i + out.margin_y) * out.width + x + out.margin_x) * 3]);
            }
        }
    }
    const Rgb8 letter{255, 220, 64};
    const int th = bitmapTextHeight(scale);
    drawBitmapText(out.rgb, out.width, out.height, (out.width - bitmapTextWidth(g.labels.top, scale)) / 2, pad, g.labels.top,
                   letter, scale);
    drawBitmapText(out.rgb, out.width, out.height, (out.width - bitmapTextWidth(g.labels.bottom, scale)) / 2,
                   out.height - pad - th, g.labels.bottom, letter, scale);
    drawBitmapText(out.rgb, out.width, out.height, (out.margin_x - bitmapTextWidth(g.labels.left, scale)) / 2,
                   (out.height - th) / 2, g.labels.left, letter, scale);
    drawBitmapText(out.rgb, out.width, out.height,
                   out.width - out.margin_x + (out.margin_x - bitmapTextWidth(g.labels.right, scale)) / 2,
                   (out.height - th) / 2, g.labels.right, letter, scale);
    return out;
}

std::array<MarkerAxis, 6> orientationMarker(const Camera& camera) {
    // The directions depend on azimuth and elevation only; the rig wants a volume and a valid size.
    Camera c = camera;
    c.width = std::clamp(c.width, 1, 16384);
    c.height = std::clamp(c.height, 1, 16384);
    if (!(c.zoom > 0) || !std::isfinite(c.zoom)) c.zoom = 1;
    Volume unit;
    unit.dims = {1, 1, 1};
    const CameraRig rig(c, unit);
    const Vec3 right = rig.right(), up = rig.up(), fwd = rig.forward();
    const std::array<std::pair<char, Vec3>, 6> dirs{{{'L', {1, 0, 0}},
                                                     {'R', {-1, 0, 0}},
                                                     {'P', {0, 1, 0}},
                                                     {'A', {0, -1, 0}},
                                                     {'S', {0, 0, 1}},
                                                     {'I', {0, 0, -1}}}};
    std::array<MarkerAxis, 6> out{};
    for (size_t i = 0; i < dirs.size(); ++i) {
        const Vec3& d = dirs[i].second;
        out[i] = {dirs[i].first, d, dot(d, right), -dot(d, up), -dot(d, fwd)};
    }
    return out;
}

}  // namespace hdrvr
