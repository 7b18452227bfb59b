#include "render/cpu/tile_caster.h"

#include "core/error.h"
#include "render/cpu/march_cells.h"
#include "render/cpu/march_cubic.h"
#include "render/cpu/march_exact.h"
#include "render/cpu/march_steps.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

namespace hdrvr::cpu {

namespace {

// One tile of rays (tiles, not rows: neighbouring rays then read the same cache lines of the volume).
// Rich: see march_exact.h.
template <OperatorKind Kind, bool Preint, bool Split, bool Rich>
void castTile(const Scene& S, int x0, int y0, int x1, int y1, Counters& n) {
    constexpr bool isDvr = Kind == OperatorKind::Dvr, isSum = Kind == OperatorKind::Sum, isMax = Kind == OperatorKind::Max;
    const RenderTables& t = *S.t;
    const Volume& vol = *S.vol;
    const Grid& g = *S.g;
    RenderResult& out = *S.out;
    const int W = out.luminance.width;
    const double invH = 1.0 / S.h, inf = std::numeric_limits<double>::infinity();
    // Max: the previous row's and this row's ray maxima within the tile (−∞ where no hit).
    std::array<float, kTile> rowA, rowB;
    float* maxRow = rowA.data();
    float* maxRowAbove = rowB.data();
    for (int y = y0; y < y1 && (!S.keepGoing || (*S.keepGoing)()); ++y, std::swap(maxRow, maxRowAbove))
    for (int x = x0; x < x1; ++x) {
        const Ray ray = S.rig->ray(x + 0.5, y + 0.5);
        // World → voxel coordinates: p_vox[d] = dot(p − origin, axis_d) / spacing_d.
        Vec3 o, dv;
        const Vec3 rel{ray.origin[0] - vol.origin_mm[0], ray.origin[1] - vol.origin_mm[1], ray.origin[2] - vol.origin_mm[2]};
        for (int d = 0; d < 3; ++d) {
            o[d] = dot(rel, vol.axis[d]) * S.inv[d];
            dv[d] = dot(ray.dir, vol.axis[d]) * S.inv[d];
        }
        // Slab intersection with the voxel box [−0.5, n − 0.5].
        double t0 = 0, t1 = inf;
        bool miss = false;
        for (int d = 0; d < 3 && !miss; ++d) {
            const double lo = -0.5, hi = vol.dims[d] - 0.5;
            if (std::abs(dv[d]) < 1e-300) {
                if (o[d] < lo || o[d] > hi) miss = true;
                continue;
            }
            double ta = (lo - o[d]) / dv[d], tb = (hi - o[d]) / dv[d];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        // Cuts narrow the segment in the same ray parameter (mm along the unit LPS direction), so every
        // march below starts and ends exactly at the cut planes.
        bool cutStart = false, cutEnd = false;
        if (!miss && !S.cuts.empty() && !clipRayInterval(S.cuts, ray.origin, ray.dir, t0, t1, cutStart, cutEnd)) miss = true;
        if (miss || !(t1 > t0)) {
            maxRow[x - x0] = -std::numeric_limits<float>::infinity();  // no hit: no guess for the next rays
            continue;
        }
        const std::int64_t nSeg = std::max<std::int64_t>(1, static_cast<std::int64_t>(ceilFast((t1 - t0) * invH - 1e-9)));
        // The common cases take a march of their own (marchFast, or marchSteps for coarse steps).
        const bool fast = !Split && !Rich && !Preint && S.mc && !S.pad;
        ExactMarch<Kind, Preint, Split, Rich> r(S, g, ray, n, o, dv, t0, t1, nSeg);
        const bool cubic = S.cubic && !Rich && S.mc && !S.pad;
        auto run = [&](float guess) {
            if (cubic && isMax) {
                // A quick march first: its maximum (a sample's, so at most the ray's) raises the
                // bound, and the cubic march then only looks into the cells that may beat it.
                const Scene& P = *S.prepass;
                std::uint64_t skippedP = 0;
                r.hit = false;  // (a march again with a lower guess starts afresh)
                r.maxX = -std::numeric_limits<float>::infinity();
                if (S.cubicMaxStep > 0) {
                    // For the split march's samples the quick march takes every eighth plane of the
                    // axis the ray crosses the most planes of, where the split march samples too: its
                    // maximum is then one of their values, and stands for the ray's where none of the
                    // others beats it. (A sample between theirs could lie nearer a smooth peak than
                    // any of them.) Without such planes there is no quick march.
                    int major = 0;
                    for (int d = 1; d < 3; ++d)
                        if (std::abs(dv[d]) > std::abs(dv[major])) major = d;
                    const double c0 = o[major] + t0 * dv[major];
                    const double first = dv[major] > 0 ? std::ceil(c0) : std::floor(c0);  // the first plane ahead
                    if (P.stepMarch && vol.dims[major] > 1 && dv[major] != 0 && first >= 0 && first <= vol.dims[major] - 1) {
                        const double tp = (first - o[major]) / dv[major], hp = kCubicSamplesPrepassPlanes / std::abs(dv[major]);
                        if (tp <= t1) {
                            const std::int64_t nP = static_cast<std::int64_t>(std::floor((t1 - tp) / hp)) + 1;
                            n.samples += marchSteps<Kind>(P, g, o, dv, tp - 0.5 * hp, tp + (double(nP) - 0.5) * hp, nP, guess, r.acc, r.maxX, r.hit, skippedP, hp);
                        }
                    }
                } else {
                    const std::int64_t nP = std::max<std::int64_t>(1, static_cast<std::int64_t>(ceilFast((t1 - t0) / P.h - 1e-9)));
                    if (P.stepMarch) n.samples += marchSteps<Kind>(P, g, o, dv, t0, t1, nP, guess, r.acc, r.maxX, r.hit, skippedP);
                    else n.samples += marchFast<Kind>(P, g, o, dv, t0, t1, nP, guess, r.acc, r.maxX, r.hit, skippedP);
                }
                const bool hit1 = r.hit;
                const float m1 = r.maxX;
                n.samples += marchCubic<Kind>(S, g, o, dv, t0, t1, hit1 ? std::max(guess, m1) : guess, r.acc, r.maxX, r.hit);
                if (hit1 && (!r.hit || m1 > r.maxX)) r.maxX = m1;
                r.hit = r.hit || hit1;
            } else if (cubic) n.samples += marchCubic<Kind>(S, g, o, dv, t0, t1, guess, r.acc, r.maxX, r.hit);
            else if (fast && S.stepMarch) n.samples += marchSteps<Kind>(S, g, o, dv, t0, t1, nSeg, guess, r.acc, r.maxX, r.hit, n.skipped);
            else if (fast) n.samples += marchFast<Kind>(S, g, o, dv, t0, t1, nSeg, guess, r.acc, r.maxX, r.hit, n.skipped);
            else r.march(guess);
        };
        if constexpr (isMax) {
            // The neighbours' maxima (left and above, within the tile, those whose rays hit the
            // volume) less a margin are a good guess: most cells then fall below it and are skipped.
            // If the ray's maximum is not above the guess, march again with a lower one, then with none.
            const float none = -std::numeric_limits<float>::infinity(), top = std::numeric_limits<float>::infinity();
            const float left = x > x0 && maxRow[x - x0 - 1] > none ? maxRow[x - x0 - 1] : top;
            const float above = y > y0 && maxRowAbove[x - x0] > none ? maxRowAbove[x - x0] : top;
            const float guess = S.mc && std::min(left, above) < top ? std::min(left, above) - S.maxMargin : none;
            run(guess);
            if (guess > none && !(r.hit && r.maxX > guess)) {
                // Most misses are near ones (the edge of a bone): 5 margins lower usually holds.
                ++n.retries;
                const float lower = guess - 5 * S.maxMargin;
                run(lower);
                if (!(r.hit && r.maxX > lower)) run(none);
            }
            // The kept segment is closed: the value at a cut is part of it (a ramp cut mid-cell has its
            // maximum there, which the steps' midpoints never reach).
            auto endSample = [&](double te) {
                const double px = o[0] + te * dv[0], py = o[1] + te * dv[1], pz = o[2] + te * dv[2];
                ++n.samples;
                if (S.pad && S.fields->isPaddingAt(px, py, pz)) return;
                const float xv = g.sample(px, py, pz);
                if (!r.hit || xv > r.maxX) r.maxX = xv;
                r.hit = true;
            };
            if (cutStart) endSample(t0);
            if (cutEnd) endSample(t1);
            maxRow[x - x0] = r.hit ? r.maxX : -std::numeric_limits<float>::infinity();
        } else {
            run(-std::numeric_limits<float>::infinity());  // (no guess: DVR and sum skip by the TF alone)
        }

        const size_t pix = size_t(y) * W + x;
        if constexpr (isDvr) {
            if constexpr (!Rich) r.I = -std::expm1(-r.acc);
            out.luminance.data[pix] = static_cast<float>(t.black_cd_m2 + t.above_black_cd_m2 * r.I);
        } else if constexpr (isSum) {
            (*S.sumAcc)[pix] = r.acc;
        } else {
            out.hit[pix] = r.hit;
            out.projected.data[pix] = r.hit ? r.maxX : 0.0f;
            if (r.hit) {
                const double lvl = t.level_tf(r.maxX);
                out.luminance.data[pix] = static_cast<float>(t.luminanceAtLevel(lvl));
                if (S.chroma) {
                    out.a_star.data[pix] = static_cast<float>(t.a_star.at(r.maxX));
                    out.b_star.data[pix] = static_cast<float>(t.b_star.at(r.maxX));
                }
            }
        }
        if (!isMax && S.chroma && r.wsum > 0) {
            out.a_star.data[pix] = static_cast<float>(r.wa / r.wsum);
            out.b_star.data[pix] = static_cast<float>(r.wb / r.wsum);
        }
    }
}

template <OperatorKind Kind, bool Preint, bool Split>
TileCaster pickRich(bool rich) {
    return rich ? &castTile<Kind, Preint, Split, true> : &castTile<Kind, Preint, Split, false>;
}

template <OperatorKind Kind>
TileCaster pickCaster(bool preint, bool split, bool rich) {
    if constexpr (Kind == OperatorKind::Max) {
        return split ? &castTile<Kind, false, true, false> : &castTile<Kind, false, false, false>;
    } else {
        if (preint) return split ? pickRich<Kind, true, true>(rich) : pickRich<Kind, true, false>(rich);
        return split ? pickRich<Kind, false, true>(rich) : pickRich<Kind, false, false>(rich);
    }
}

}  // namespace

TileCaster pickTileCaster(OperatorKind kind, bool preint, bool split, bool rich) {
    switch (kind) {
        case OperatorKind::Dvr: return pickCaster<OperatorKind::Dvr>(preint, split, rich);
        case OperatorKind::Sum: return pickCaster<OperatorKind::Sum>(preint, split, rich);
        case OperatorKind::Max: return pickCaster<OperatorKind::Max>(false, split, false);
    }
    throw Error("cpu-raycaster: operator kind " + std::to_string(static_cast<int>(kind)) + " has no march");
}

}  // namespace hdrvr::cpu
