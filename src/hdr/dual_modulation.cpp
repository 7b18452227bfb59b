#include "hdr/dual_modulation.h"

#include "hdr/parallel.h"
#include "hdr/quantize.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {
namespace {

// Second moment of a radial profile w(r) (r in element spacings) as an equivalent Gaussian σ:
// per-axis variance = ∫w(r) r² 2πr dr / (2 ∫w(r) 2πr dr). The separable Gaussian keeps the field
// computation at O(grid · radius); measured PSFs of LED backlights are close to Gaussian cores.
double equivalentSigma(const Backlight& b) {
    if (b.psf_radial.empty()) return b.psf_sigma;
    double m0 = 0, m2 = 0;
    for (size_t i = 0; i < b.psf_radial.size(); ++i) {
        const double r = i * b.psf_radial_step;  // display_profile.h: weight i sits at radius i·step
        m0 += b.psf_radial[i] * r;
        m2 += b.psf_radial[i] * r * r * r;
    }
    return std::max(1e-3, std::sqrt(m2 / (2 * m0)));
}

}  // namespace

BacklightModel::BacklightModel(const DisplayProfile& profile, int imageWidth, int imageHeight)
    : iw_(imageWidth), ih_(imageHeight) {
    const Backlight& b = *profile.spec().backlight;
    cols_ = b.cols;
    rows_ = b.rows;
    leak_ = b.leak;
    // Oversample coarse backlights (LED grids) so the field is smooth at pixel scale: about 5 image
    // pixels per grid cell, at most 8 cells per element. Projector rasters are used as they are.
    over_ = std::clamp(static_cast<int>(std::lround(double(imageWidth) / cols_ / 5.0)), 1, 8);
    gw_ = cols_ * over_;
    gh_ = rows_ * over_;
    const double sigma = equivalentSigma(b) * over_;
    const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
    kernel_.resize(2 * radius + 1);
    double sum = 0;
    for (int i = -radius; i <= radius; ++i) sum += kernel_[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    for (float& k : kernel_) k = static_cast<float>(k / sum);
    normField_.assign(static_cast<size_t>(gw_) * gh_, 1.0f);
    blur(normField_);
    mapX_.resize(iw_);
    mapY_.resize(ih_);
    for (int x = 0; x < iw_; ++x) mapX_[x] = std::clamp(float((x + 0.5) * gw_ / iw_ - 0.5), 0.0f, float(gw_ - 1));
    for (int y = 0; y < ih_; ++y) mapY_[y] = std::clamp(float((y + 0.5) * gh_ / ih_ - 0.5), 0.0f, float(gh_ - 1));
    gridXOf_.resize(iw_);
    gridYOf_.resize(ih_);
    for (int x = 0; x < iw_; ++x) gridXOf_[x] = std::clamp(static_cast<int>(std::lround(mapX_[x])), 0, gw_ - 1);
    for (int y = 0; y < ih_; ++y) gridYOf_[y] = std::clamp(static_cast<int>(std::lround(mapY_[y])), 0, gh_ - 1);
}

void BacklightModel::blur(std::vector<float>& g) const {
    // Separable convolution with zero outside the grid (light that would fall off the panel).
    const int r = static_cast<int>(kernel_.size() / 2);
    std::vector<float>& tmp = scratch_;
    tmp.resize(g.size());
    parallelFor(0, gh_, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
            const float* row = &g[y * gw_];
            for (int x = 0; x < gw_; ++x) {
                float s = 0;
                const int a = std::max(0, x - r), e = std::min(gw_ - 1, x + r);
                for (int k = a; k <= e; ++k) s += kernel_[k - x + r] * row[k];
                tmp[y * gw_ + x] = s;
            }
        }
    }, 8);
    parallelFor(0, gh_, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
            const int a = std::max<int>(0, static_cast<int>(y) - r), e = std::min<int>(gh_ - 1, static_cast<int>(y) + r);
            float* out = &g[y * gw_];
            std::fill(out, out + gw_, 0.0f);
            for (int k = a; k <= e; ++k) {
                const float w = kernel_[k - y + r];
                const float* in = &tmp[static_cast<size_t>(k) * gw_];
                for (int x = 0; x < gw_; ++x) out[x] += w * in[x];
            }
        }
    }, 8);
}

void BacklightModel::field(const std::vector<float>& drives, std::vector<float>& g) const {
    g.resize(static_cast<size_t>(gw_) * gh_);
    parallelFor(0, gh_, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t gy = y0; gy < y1; ++gy)
            for (int gx = 0; gx < gw_; ++gx) g[gy * gw_ + gx] = drives[(gy / over_) * cols_ + gx / over_];
    }, 16);
    blur(g);
    const float leak = static_cast<float>(leak_);
    parallelFor(0, static_cast<std::ptrdiff_t>(g.size()), [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i) g[i] = leak + (1.0f - leak) * std::min(1.0f, g[i] / normField_[i]);
    }, 1 << 14);
}

int BacklightModel::gridX(int x) const { return gridXOf_[x]; }
int BacklightModel::gridY(int y) const { return gridYOf_[y]; }

namespace {

struct PanelTable {
    std::vector<float> t;  // transmittance per DDL, increasing
    ThresholdIndex nearestIndex;
    explicit PanelTable(const DisplayProfile& p) {
        const double tmin = 1.0 / p.spec().panel.contrast;
        std::vector<double> levels(p.panelMaxDdl() + 1);
        for (size_t d = 0; d < levels.size(); ++d) levels[d] = tmin + (1 - tmin) * p.panelOutput(double(d));
        t.assign(levels.begin(), levels.end());
        nearestIndex = ThresholdIndex(geometricMidpoints(levels));
    }
    // The DDL whose transmittance is nearest to `want` in ratio (luminance error is relative).
    std::uint16_t nearest(float want) const { return static_cast<std::uint16_t>(nearestIndex(want)); }
};

double modelFloor(const DisplayProfile& p) {
    const auto& s = p.spec();
    return std::max(0.0, s.black_cd_m2 - s.peak_cd_m2 * s.backlight->leak / s.panel.contrast);
}

}  // namespace

Factorization factorizeDualModulation(const Image& target, const DisplayProfile& profile, const BacklightModel& m,
                                      int iterations) {
    Factorization f;
    factorizeDualModulation(target, profile, m, iterations, f);
    return f;
}

void factorizeDualModulation(const Image& target, const DisplayProfile& profile, const BacklightModel& m, int iterations,
                             Factorization& f) {
    auto& w = m.workspace();
    const auto& s = profile.spec();
    const int W = target.width, H = target.height;
    const double floorL = modelFloor(profile), span = s.peak_cd_m2 - floorL;
    const float amb = static_cast<float>(s.ambient_cd_m2);
    const double base = floorL + s.ambient_cd_m2;  // what a fully closed display shows at the eye
    const int gw = m.gridWidth(), gh = m.gridHeight();

    // 1. Required relative light r = (L − ambient − floor)/(peak − floor), max-pooled onto the grid.
    const auto relativeLight = [&](float L) {
        return std::clamp(static_cast<float>((L - amb - floorL) / span), 0.0f, 1.0f);
    };
    std::vector<float>& need = w.need;
    need.assign(static_cast<size_t>(gw) * gh, 0.0f);
    std::vector<int> rowStart(gh + 1, H);
    for (int y = H - 1; y >= 0; --y) rowStart[m.gridY(y)] = y;
    for (int gy = gh - 1; gy >= 0; --gy) rowStart[gy] = std::min(rowStart[gy], rowStart[gy + 1]);
    parallelFor(0, gh, [&](std::ptrdiff_t g0, std::ptrdiff_t g1) {
        for (int y = rowStart[g0]; y < rowStart[g1]; ++y) {
            const int gy = m.gridY(y);
            for (int x = 0; x < W; ++x) {
                const size_t i = static_cast<size_t>(y) * W + x;
                const float r = relativeLight(target.data[i]);
                float& n = need[static_cast<size_t>(gy) * gw + m.gridX(x)];
                n = std::max(n, r);
            }
        }
    }, 1);
    // An image coarser than the grid leaves cells without a pixel centre: they take the pixel under
    // their own centre, so the whole backlight sees the image.
    if (W < gw || H < gh) {
        for (int gy = 0; gy < gh; ++gy) {
            const int y = std::clamp(static_cast<int>((gy + 0.5) * H / gh), 0, H - 1);
            for (int gx = 0; gx < gw; ++gx) {
                const int x = std::clamp(static_cast<int>((gx + 0.5) * W / gw), 0, W - 1);
                float& n = need[static_cast<size_t>(gy) * gw + gx];
                n = std::max(n, relativeLight(target.data[static_cast<size_t>(y) * W + x]));
            }
        }
    }
    // Bilinear sampling reads the neighbouring cells too: dilate by one cell.
    std::vector<float>& dil = w.dilated;
    dil.resize(need.size());
    parallelFor(0, gh, [&](std::ptrdiff_t g0, std::ptrdiff_t g1) {
        for (std::ptrdiff_t gy = g0; gy < g1; ++gy) {
            const float* up = &need[static_cast<size_t>(std::max<std::ptrdiff_t>(gy - 1, 0)) * gw];
            const float* mid = &need[static_cast<size_t>(gy) * gw];
            const float* down = &need[static_cast<size_t>(std::min<std::ptrdiff_t>(gy + 1, gh - 1)) * gw];
            float* out = &dil[static_cast<size_t>(gy) * gw];
            for (int gx = 0; gx < gw; ++gx) {
                const int l = std::max(gx - 1, 0), rr = std::min(gx + 1, gw - 1);
                out[gx] = std::max({up[l], up[gx], up[rr], mid[l], mid[gx], mid[rr], down[l], down[gx], down[rr]});
            }
        }
    }, 8);
    need.swap(dil);

    // 2. Backlight drives: start at the local maximum over each element's cells (plus headroom, so
    //    the panel works near full transmission where its 8-bit steps are finest in ratio), then raise
    //    elements whose field falls short of what their cells need. Drive ∈ [0, 1].
    constexpr float kHeadroom = 0.94f;
    const int cols = m.cols(), rows = m.rows();
    std::vector<float>& drive = w.drive;
    drive.assign(static_cast<size_t>(cols) * rows, 0.0f);
    const float leak = static_cast<float>(m.leak());
    const auto toDrive = [leak](float r) { return std::clamp((r / kHeadroom - leak) / (1 - leak), 0.0f, 1.0f); };
    const int over = gh / rows;
    // Per element row (over grid rows each), so threads never share an element.
    const auto forElementRows = [&](auto&& body) {
        parallelFor(0, rows, [&](std::ptrdiff_t r0, std::ptrdiff_t r1) {
            for (std::ptrdiff_t er = r0; er < r1; ++er)
                for (int gy = static_cast<int>(er) * over; gy < (static_cast<int>(er) + 1) * over; ++gy)
                    for (int gx = 0; gx < gw; ++gx) body(static_cast<size_t>(er) * cols + gx / over, static_cast<size_t>(gy) * gw + gx);
        }, 4);
    };
    forElementRows([&](size_t e, size_t g) { drive[e] = std::max(drive[e], toDrive(need[g])); });
    std::vector<float>& field = w.field;
    std::vector<float>& ratio = w.ratio;
    ratio.resize(drive.size());
    for (int it = 0; it < iterations; ++it) {
        m.field(drive, field);
        std::fill(ratio.begin(), ratio.end(), 0.0f);
        forElementRows([&](size_t e, size_t g) { ratio[e] = std::max(ratio[e], need[g] / (kHeadroom * std::max(field[g], 1e-6f))); });
        bool changed = false;
        for (size_t e = 0; e < drive.size(); ++e)
            if (ratio[e] > 1.0f && drive[e] < 1.0f) {
                drive[e] = std::min(1.0f, drive[e] * ratio[e] + 1e-4f);
                changed = true;
            }
        if (!changed) break;
    }

    // 3. Quantize the drives (rounding up keeps the field at or above what was solved), and compute
    //    the field the display will really produce.
    const int maxB = (1 << s.backlight->drive_bits) - 1;
    f.backlight_drive.resize(drive.size());
    std::vector<float>& quantized = w.quantized;
    quantized.resize(drive.size());
    for (size_t e = 0; e < drive.size(); ++e) {
        const auto q = static_cast<std::uint16_t>(std::clamp(std::ceil(drive[e] * maxB - 1e-4f), 0.0f, float(maxB)));
        f.backlight_drive[e] = q;
        quantized[e] = float(q) / maxB;
    }
    m.field(quantized, f.field);

    // 4. LCD compensation: t = r / B, clamped to the panel's range, to the nearest DDL.
    const PanelTable panel(profile);
    const float tmin = panel.t.front(), tmax = panel.t.back();
    f.panel_drive.resize(target.pixels());
    std::vector<size_t> hiCount(H, 0), loCount(H, 0);
    parallelFor(0, H, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
            for (int x = 0; x < W; ++x) {
                const size_t i = static_cast<size_t>(y) * W + x;
                const float B = m.sample(f.field, x, static_cast<int>(y));
                const float r = relativeLight(target.data[i]);
                float t = r / std::max(B, 1e-9f);
                if (t > tmax * 1.0005f) ++hiCount[y];
                // Halo: even a closed panel lets more through than asked, by over 0.1% at the eye.
                else if ((B * tmin - r) * span > 1e-3 * (r * span + base)) ++loCount[y];
                t = std::clamp(t, tmin, tmax);
                f.panel_drive[i] = panel.nearest(t);
            }
        }
    }, 16);
    f.clipped_high = f.clipped_low = 0;
    for (int y = 0; y < H; ++y) {
        f.clipped_high += hiCount[y];
        f.clipped_low += loCount[y];
    }
}

Image simulateDualModulation(const Factorization& f, const DisplayProfile& profile, const BacklightModel& m, int W, int H) {
    const auto& s = profile.spec();
    const double floorL = modelFloor(profile);
    const float span = static_cast<float>(s.peak_cd_m2 - floorL);
    const float base = static_cast<float>(floorL + s.ambient_cd_m2);
    const PanelTable panel(profile);
    Image out(W, H, 1);
    parallelFor(0, H, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t y = y0; y < y1; ++y)
            for (int x = 0; x < W; ++x) {
                const size_t i = static_cast<size_t>(y) * W + x;
                out.data[i] = base + span * m.sample(f.field, x, static_cast<int>(y)) * panel.t[f.panel_drive[i]];
            }
    }, 16);
    return out;
}

}  // namespace hdrvr
