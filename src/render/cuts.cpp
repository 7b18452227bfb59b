#include "render/cuts.h"

#include "core/error.h"
#include "core/format_number.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hdrvr {

namespace {

bool finite(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
std::string text(const Vec3& v) { return formatNumber(v[0]) + "," + formatNumber(v[1]) + "," + formatNumber(v[2]); }

// The unit normal and the offset scaled with it.
HalfSpace unit(const HalfSpace& h) {
    const double len = std::sqrt(dot3(h.normal, h.normal));
    return {{h.normal[0] / len, h.normal[1] / len, h.normal[2] / len}, h.offset / len};
}

void checkNormal(const Vec3& n, const std::string& what) {
    if (!finite(n)) throw InputError("render: " + what + " normal " + text(n) + "; expected finite numbers");
    if (!(dot3(n, n) > 1e-24)) throw InputError("render: " + what + " normal " + text(n) + "; expected a non-zero vector");
}

}  // namespace

CropBox volumeBounds(const Volume& v) {
    CropBox b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
    for (int corner = 0; corner < 8; ++corner) {
        Vec3 p = v.origin_mm;
        for (int d = 0; d < 3; ++d) {
            const double at = ((corner >> d) & 1 ? v.dims[d] - 0.5 : -0.5) * v.spacing_mm[d];
            for (int e = 0; e < 3; ++e) p[e] += at * v.axis[d][e];
        }
        for (int e = 0; e < 3; ++e) {
            b.lo[e] = std::min(b.lo[e], p[e]);
            b.hi[e] = std::max(b.hi[e], p[e]);
        }
    }
    return b;
}

void checkCuts(const Cuts& c) {
    if (c.crop) {
        const CropBox& b = *c.crop;
        if (!finite(b.lo) || !finite(b.hi))
            throw InputError("render: crop box " + text(b.lo) + " to " + text(b.hi) + " mm; expected finite numbers");
        for (int d = 0; d < 3; ++d)
            if (!(b.lo[d] <= b.hi[d]))
                throw InputError("render: crop box " + std::string(1, "xyz"[d]) + " range " + formatNumber(b.lo[d]) + ":" +
                                 formatNumber(b.hi[d]) + " mm is empty; expected low <= high");
    }
    if (c.clips.size() > size_t(kMaxClipPlanes))
        throw InputError("render: " + std::to_string(c.clips.size()) + " clip planes; expected at most " +
                         std::to_string(kMaxClipPlanes));
    for (const HalfSpace& h : c.clips) {
        checkNormal(h.normal, "clip plane");
        if (!std::isfinite(h.offset)) throw InputError("render: clip plane offset " + formatNumber(h.offset) + "; expected a finite number");
    }
    if (c.slab) {
        const Slab& s = *c.slab;
        if (!finite(s.centre)) throw InputError("render: slab centre " + text(s.centre) + " mm; expected finite numbers");
        if (!(s.thickness_mm > 0) || !std::isfinite(s.thickness_mm))
            throw InputError("render: slab thickness " + formatNumber(s.thickness_mm) + " mm; expected a finite number > 0 mm");
        if (s.normal) checkNormal(*s.normal, "slab");
    }
}

std::vector<HalfSpace> cutHalfSpaces(const Cuts& c, const Vec3& viewDir) {
    std::vector<HalfSpace> out;
    if (c.crop) {
        for (int d = 0; d < 3; ++d) {
            Vec3 n{0, 0, 0};
            n[d] = 1;
            out.push_back({n, c.crop->lo[d]});
            n[d] = -1;
            out.push_back({n, -c.crop->hi[d]});
        }
    }
    for (const HalfSpace& h : c.clips) out.push_back(unit(h));
    if (c.slab) {
        const HalfSpace n = unit({c.slab->normal.value_or(viewDir), 0});
        const double mid = dot3(n.normal, c.slab->centre), half = 0.5 * c.slab->thickness_mm;
        out.push_back({n.normal, mid - half});
        out.push_back({{-n.normal[0], -n.normal[1], -n.normal[2]}, -(mid + half)});
    }
    return out;
}

bool clipRayInterval(const std::vector<HalfSpace>& halfSpaces, const Vec3& origin, const Vec3& dir, double& t0,
                     double& t1, bool& cutStart, bool& cutEnd) {
    cutStart = cutEnd = false;
    for (const HalfSpace& h : halfSpaces) {
        // n·(origin + t·dir) ≥ offset  ⇔  t·(n·dir) ≥ offset − n·origin.
        const double nd = dot3(h.normal, dir), rest = h.offset - dot3(h.normal, origin);
        if (nd == 0) {
            if (rest > 0) return false;  // parallel to the plane, outside it
            continue;
        }
        const double tc = rest / nd;
        if (nd > 0) {
            if (tc > t0) {
                t0 = tc;
                cutStart = true;
            }
        } else if (tc < t1) {
            t1 = tc;
            cutEnd = true;
        }
    }
    return t1 > t0;
}

}  // namespace hdrvr
