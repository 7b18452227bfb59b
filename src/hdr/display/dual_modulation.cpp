#include "hdr/display/dual_modulation.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/perception/jnd_error.h"
#include "core/parallel.h"
#include "core/quantize.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <tuple>
#include <type_traits>
#include <utility>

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
    // Band weights: grid coordinate i sees element e with Σ_{cells c of e, |c − i| ≤ radius} k(c − i)
    // (zero outside the grid: light that would fall off the panel).
    const auto bands = [&](int n, int elements, int& band, std::vector<int>& first, std::vector<float>& weight) {
        band = std::min(elements, (2 * radius + over_ - 1) / over_ + 2);
        first.resize(n);
        weight.assign(static_cast<size_t>(n) * band, 0.0f);
        for (int i = 0; i < n; ++i) {
            const int lo = std::max(0, i - radius) / over_;
            first[i] = std::clamp(lo, 0, elements - band);
            for (int c = std::max(0, i - radius); c <= std::min(n - 1, i + radius); ++c)
                weight[static_cast<size_t>(i) * band + (c / over_ - first[i])] += kernel_[c - i + radius];
        }
    };
    bands(gw_, cols_, bandX_, firstX_, weightX_);
    bands(gh_, rows_, bandY_, firstY_, weightY_);
    if (over_ == 1 && gw_ > 0) {
        runOffset_ = firstX_[gw_ / 2] - gw_ / 2;
        runBegin_ = runEnd_ = gw_ / 2;
        while (runBegin_ > 0 && firstX_[runBegin_ - 1] == runBegin_ - 1 + runOffset_) --runBegin_;
        while (runEnd_ < gw_ && firstX_[runEnd_] == runEnd_ + runOffset_) ++runEnd_;
        weightXT_.resize(static_cast<size_t>(bandX_) * gw_);
        for (int gx = 0; gx < gw_; ++gx)
            for (int k = 0; k < bandX_; ++k) weightXT_[static_cast<size_t>(k) * gw_ + gx] = weightX_[static_cast<size_t>(gx) * bandX_ + k];
    }
    separable(std::vector<float>(static_cast<size_t>(cols_) * rows_, 1.0f), normField_);
    mapX_.resize(iw_);
    mapY_.resize(ih_);
    for (int x = 0; x < iw_; ++x) mapX_[x] = std::clamp(float((x + 0.5) * gw_ / iw_ - 0.5), 0.0f, float(gw_ - 1));
    for (int y = 0; y < ih_; ++y) mapY_[y] = std::clamp(float((y + 0.5) * gh_ / ih_ - 0.5), 0.0f, float(gh_ - 1));
    gridXOf_.resize(iw_);
    gridYOf_.resize(ih_);
    for (int x = 0; x < iw_; ++x) gridXOf_[x] = std::clamp(static_cast<int>(std::lround(mapX_[x])), 0, gw_ - 1);
    for (int y = 0; y < ih_; ++y) gridYOf_[y] = std::clamp(static_cast<int>(std::lround(mapY_[y])), 0, gh_ - 1);
}

void BacklightModel::separable(const std::vector<float>& d, std::vector<float>& g) const {
    // Σ_e d_e PSF_e on the grid: the PSF is separable and each element is a box of over × over
    // cells, so first along y (element rows → grid rows), then along x (element columns → grid
    // columns): O(grid · band) instead of a blur of the upsampled drives, O(grid · PSF width).
    std::vector<float>& t = scratch_;
    t.resize(static_cast<size_t>(gh_) * cols_);
    g.resize(static_cast<size_t>(gw_) * gh_);
    parallelFor(0, gh_, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t gy = y0; gy < y1; ++gy) {
            float* row = &t[static_cast<size_t>(gy) * cols_];
            std::fill(row, row + cols_, 0.0f);  // row by row, while it is in cache
            for (int k = 0; k < bandY_; ++k) {
                const float w = weightY_[static_cast<size_t>(gy) * bandY_ + k];
                const float* in = &d[static_cast<size_t>(firstY_[gy] + k) * cols_];
                for (int c = 0; c < cols_; ++c) row[c] += w * in[c];
            }
            float* out = &g[static_cast<size_t>(gy) * gw_];
            const auto cellByCell = [&](int from, int to) {
                for (int gx = from; gx < to; ++gx) {
                    const float* w = &weightX_[static_cast<size_t>(gx) * bandX_];
                    const float* in = row + firstX_[gx];
                    float s = 0;
                    for (int k = 0; k < bandX_; ++k) s += w[k] * in[k];
                    out[gx] = s;
                }
            };
            cellByCell(0, runBegin_);
            std::fill(out + runBegin_, out + runEnd_, 0.0f);
            for (int k = 0; k < bandX_ && runBegin_ < runEnd_; ++k) {
                const float* w = &weightXT_[static_cast<size_t>(k) * gw_];
                const float* in = row + runOffset_ + k;
                for (int gx = runBegin_; gx < runEnd_; ++gx) out[gx] += w[gx] * in[gx];
            }
            cellByCell(runEnd_, gw_);
        }
    }, 8);
}

void BacklightModel::field(const std::vector<float>& drives, std::vector<float>& g) const {
    separable(drives, g);
    const float leak = static_cast<float>(leak_);
    parallelFor(0, static_cast<std::ptrdiff_t>(g.size()), [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i) g[i] = leak + (1.0f - leak) * std::min(1.0f, g[i] / normField_[i]);
    }, 1 << 14);
}

void BacklightModel::fieldAdjoint(const std::vector<float>& perCell, const std::vector<float>& gridField,
                                  std::vector<float>& perElement) const {
    const std::vector<float>* in[] = {&perCell};
    std::vector<float>* out[] = {&perElement};
    adjoint<1>(in, gridField, out);
}

void BacklightModel::fieldAdjoint(const std::vector<float>& perCellA, const std::vector<float>& perCellB,
                                  const std::vector<float>& gridField, std::vector<float>& perElementA,
                                  std::vector<float>& perElementB) const {
    const std::vector<float>* in[] = {&perCellA, &perCellB};
    std::vector<float>* out[] = {&perElementA, &perElementB};
    adjoint<2>(in, gridField, out);
}

template <int N>
void BacklightModel::adjoint(const std::vector<float>* const* perCell, const std::vector<float>& gridField,
                             std::vector<float>* const* perElement) const {
    // Transpose of separable() after the normalisation's derivative (1 − leak)/Σ PSF.
    std::vector<float>* u[2] = {&scratch_, &scratch2_};
    for (int c = 0; c < N; ++c) u[c]->assign(static_cast<size_t>(gh_) * cols_, 0.0f);
    const float scale = static_cast<float>(1.0 - leak_);
    parallelFor(0, gh_, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t gy = y0; gy < y1; ++gy) {
            for (int gx = 0; gx < gw_; ++gx) {
                const size_t i = static_cast<size_t>(gy) * gw_ + gx;
                if (gridField[i] >= 1.0f) continue;
                const float* w = &weightX_[static_cast<size_t>(gx) * bandX_];
                for (int c = 0; c < N; ++c) {
                    const float p = (*perCell[c])[i];
                    if (p == 0.0f) continue;
                    const float v = p * scale / normField_[i];
                    float* out = &(*u[c])[static_cast<size_t>(gy) * cols_] + firstX_[gx];
                    for (int k = 0; k < bandX_; ++k) out[k] += w[k] * v;
                }
            }
        }
    }, 8);
    for (int c = 0; c < N; ++c) perElement[c]->assign(static_cast<size_t>(cols_) * rows_, 0.0f);
    // By element columns, so no two threads add into one element (and the order is fixed).
    parallelFor(0, cols_, [&](std::ptrdiff_t c0, std::ptrdiff_t c1) {
        for (int gy = 0; gy < gh_; ++gy)
            for (int k = 0; k < bandY_; ++k) {
                const float w = weightY_[static_cast<size_t>(gy) * bandY_ + k];
                for (int c = 0; c < N; ++c) {
                    float* out = &(*perElement[c])[static_cast<size_t>(firstY_[gy] + k) * cols_];
                    const float* in = &(*u[c])[static_cast<size_t>(gy) * cols_];
                    for (std::ptrdiff_t e = c0; e < c1; ++e) out[e] += w * in[e];
                }
            }
    }, 8);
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

// J(base + span·v) and dJ/dv for relative light v ∈ [0, 1], tabulated on s = v^¼: dense near black,
// where j grows like √L, and about 0.2 JND per step at 8500 cd/m², linearly interpolated.
class RelativeJnd {
public:
    RelativeJnd(double base, double span) : j_(kSteps + 2), slope_(kSteps + 2) {
        const JndTable& t = jndTable();
        for (int i = 0; i <= kSteps + 1; ++i) {
            const double s = std::min(1.0, double(i) / kSteps), L = base + span * s * s * s * s, h = 1e-4 * L;
            j_[i] = static_cast<float>(t.index(L));
            slope_[i] = static_cast<float>((t.index(L + h) - t.index(L - h)) / (2 * h) * span);
        }
    }
    float index(float v, float* slope = nullptr) const {
        const float s = std::sqrt(std::sqrt(std::clamp(v, 0.0f, 1.0f))) * kSteps;
        const int i = std::min(static_cast<int>(s), kSteps - 1);
        const float a = s - static_cast<float>(i);
        if (slope) *slope = slope_[i] + a * (slope_[i + 1] - slope_[i]);
        return j_[i] + a * (j_[i + 1] - j_[i]);
    }

private:
    static constexpr int kSteps = 4096;
    std::vector<float> j_, slope_;
};

// The panel's quantization step in ratio around transmittance t: δ_d = ln(t_{d+1} / t_d) placed at the
// levels' geometric midpoint, linear in between, and dδ/dt; tabulated on s = t^¼. Nearest-in-ratio
// rounding leaves an error uniform in ±δ/2 of ln t, so S·δ/√12 is its rms in JND where S = dJ/d ln L.
class PanelSteps {
public:
    explicit PanelSteps(const std::vector<float>& levels) : d_(kSteps + 2), slope_(kSteps + 2, 0.0f) {
        std::vector<double> at, del;
        for (size_t i = 0; i + 1 < levels.size(); ++i) {
            at.push_back(std::sqrt(double(levels[i]) * levels[i + 1]));
            del.push_back(std::log(double(levels[i + 1]) / levels[i]));
        }
        std::vector<double> t(kSteps + 2);
        for (int k = 0; k <= kSteps + 1; ++k) {
            const double s = std::min(1.0, double(k) / kSteps);
            t[k] = s * s * s * s;
            const size_t j = std::upper_bound(at.begin(), at.end(), t[k]) - at.begin();
            if (at.empty()) d_[k] = 0;
            else if (j == 0) d_[k] = static_cast<float>(del.front());
            else if (j == at.size()) d_[k] = static_cast<float>(del.back());
            else d_[k] = static_cast<float>(del[j - 1] + (del[j] - del[j - 1]) * (t[k] - at[j - 1]) / (at[j] - at[j - 1]));
        }
        for (int k = 1; k <= kSteps; ++k) slope_[k] = static_cast<float>((d_[k + 1] - d_[k - 1]) / std::max(1e-30, t[k + 1] - t[k - 1]));
    }
    float at(float t, float& slope) const {
        const float s = std::sqrt(std::sqrt(std::clamp(t, 0.0f, 1.0f))) * kSteps;
        const int i = std::min(static_cast<int>(s), kSteps - 1);
        const float a = s - static_cast<float>(i);
        slope = slope_[i] + a * (slope_[i + 1] - slope_[i]);
        return d_[i] + a * (d_[i + 1] - d_[i]);
    }

private:
    static constexpr int kSteps = 2048;
    std::vector<float> d_, slope_;
};

// The error the eye would see, per pixel: where r/B leaves [tmin, tmax] the panel cannot fix it and
// e = j(shown) − j(asked); inside, the panel's rounding leaves an rms of S·δ(r/B)/√12 (PanelSteps),
// which grows where a bright backlight forces the panel down to its coarse steps. One pass returns
// Σ e⁴ and, when `grad` is given, ∂(Σ e⁴)/∂field and its Gauss-Newton curvature Σ 12 e² (∂e/∂field)²
// per grid cell, scattered through
// the bilinear interpolation. Rows go in fixed chunks, even chunks then odd (no two running
// chunks touch one grid row), so the sums are the same for any thread count.
struct PixelLoss {
    const BacklightModel& m;
    const std::vector<float>& rel;
    const std::vector<float>& rms;    // S/√12 per pixel (JND per unit of ln L at the asked light)
    const std::vector<float>& asked;  // j(asked) per pixel
    int W, H, stride;                 // every stride-th pixel of every stride-th row
    float tmin, tmax;
    const RelativeJnd& jnd;
    const PanelSteps& steps;

    double operator()(const std::vector<float>& field, std::vector<float>* grad, std::vector<float>* curv) const {
        const int gw = m.gridWidth(), gh = m.gridHeight();
        if (grad) {
            grad->assign(field.size(), 0.0f);
            curv->assign(field.size(), 0.0f);
        }
        const int rowsPerCell = (H + gh - 1) / gh;
        const int chunks = std::clamp(H / (3 * rowsPerCell + 3), 1, 64);
        std::vector<double> chunkLoss(chunks, 0.0);
        const auto run = [&](int c) {
            double loss = 0;
            const int ya = static_cast<int>(std::int64_t(c) * H / chunks), yb = static_cast<int>(std::int64_t(c + 1) * H / chunks);
            for (int y = (ya + stride - 1) / stride * stride; y < yb; y += stride) {
                const float fy = m.gridCoordY(y);
                const int y0 = static_cast<int>(fy), y1 = y0 + 1 < gh ? y0 + 1 : y0;
                const float ay = fy - static_cast<float>(y0);
                const float* r0 = &field[static_cast<size_t>(y0) * gw];
                const float* r1 = &field[static_cast<size_t>(y1) * gw];
                const float* req = &rel[static_cast<size_t>(y) * W];
                const float* q = &rms[static_cast<size_t>(y) * W];
                const float* ja = &asked[static_cast<size_t>(y) * W];
                for (int x = 0; x < W; x += stride) {
                    const float fx = m.gridCoordX(x);
                    const int x0 = static_cast<int>(fx), x1 = x0 + 1 < gw ? x0 + 1 : x0;
                    const float ax = fx - static_cast<float>(x0);
                    const float B = (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
                    const float r = req[x];
                    float e, de;  // error (JND) and ∂e/∂B
                    if (B * tmax < r || B * tmin > r) {
                        // backlight too dim (the open panel shows too little) or halo (the closed one too much)
                        const float t = B * tmax < r ? tmax : tmin;
                        float slope;
                        e = jnd.index(B * t, &slope) - ja[x];
                        de = slope * t;
                    } else {
                        if (!(B > 0) || q[x] == 0) continue;
                        const float t = r / B;
                        float slope;
                        e = q[x] * steps.at(t, slope);
                        de = -q[x] * slope * t / B;
                    }
                    // Σ e⁴ rather than Σ e²: the tail (the p99 a reader sees) weighs more than the body.
                    const float e2 = e * e;
                    loss += double(e2) * e2;
                    if (!grad) continue;
                    const float g = 4 * e2 * e * de, h = 12 * e2 * de * de;
                    const float w00 = (1 - ay) * (1 - ax), w01 = (1 - ay) * ax, w10 = ay * (1 - ax), w11 = ay * ax;
                    float* G0 = &(*grad)[static_cast<size_t>(y0) * gw];
                    float* G1 = &(*grad)[static_cast<size_t>(y1) * gw];
                    float* C0 = &(*curv)[static_cast<size_t>(y0) * gw];
                    float* C1 = &(*curv)[static_cast<size_t>(y1) * gw];
                    G0[x0] += w00 * g; G0[x1] += w01 * g; G1[x0] += w10 * g; G1[x1] += w11 * g;
                    C0[x0] += w00 * h; C0[x1] += w01 * h; C1[x0] += w10 * h; C1[x1] += w11 * h;
                }
            }
            chunkLoss[c] = loss;
        };
        for (int phase = 0; phase < 2; ++phase)
            parallelFor(0, (chunks - phase + 1) / 2, [&](std::ptrdiff_t a, std::ptrdiff_t b) {
                for (std::ptrdiff_t k = a; k < b; ++k) run(static_cast<int>(2 * k + phase));
            });
        double total = 0;
        for (double l : chunkLoss) total += l;
        return total;
    }
};

// Moves the drive (0 … 1 per element) downhill in Σ e⁴, from Seetzen's. Each step is Newton's on a
// diagonal bound of the Hessian (Gershgorin: a pixel's field changes by at most (1 − leak) · the
// largest drive change, so Σ_x h_x ∂B/∂d_e · (1 − leak) bounds row e), scaled by ω; a step that does
// not lower the loss is taken back and ω halved (and kept below that from then on), one that does
// lets ω double.
// After step kFirstCheck and every kCheckEvery steps from there, `promising(drive)` estimates what the display
// would show (an Estimate: its p99 and mean JND error against Seetzen's). Σ e⁴ is not what the
// reader sees: on a frame whose p99 is clipping no backlight fixes, or where spreading a few pixels'
// error over many raises the mean, the descent lowers it while the verdict stays "worse". Where the
// estimate refuses the drive and a criterion that fails (p99 or mean above Seetzen's) would still
// fail when its gap keeps shrinking at the pace since the last check for the remaining steps, the
// descent gives up: false, and Seetzen's is kept. (Measured on the test frames and the bench's: the
// drives it gives up on were all refused at the end of the full descent.)
struct Estimate {
    bool lower;  // p99 and mean no higher than Seetzen's
    double p99Gap, meanGap;  // this drive's minus Seetzen's
};

// std::round for |v| < 2^23, inline (the library call is not, without SSE4.1): v − trunc(v) is exact there.
inline float roundHalfAway(float v) {
    const float t = static_cast<float>(static_cast<int>(v));
    return v - t >= 0.5f ? t + 1 : t - v >= 0.5f ? t - 1 : t;
}

template <typename Check>
bool optimizeDrive(const Image& target, const DisplayProfile& profile, const BacklightModel& m, double floorL,
                   double span, const std::vector<float>& panelLevels, std::vector<float>& drive, Check&& promising) {
    const float tmin = panelLevels.front(), tmax = panelLevels.back();
    // Steps are taken on drive values the backlight can show (a projector's 8-bit steps are coarse
    // near black), so the loss that is compared is the one the display gets.
    const float maxB = static_cast<float>((1 << profile.spec().backlight->drive_bits) - 1);
    for (float& d : drive) d = std::clamp(std::ceil(d * maxB - 1e-4f), 0.0f, maxB) / maxB;  // Seetzen's, as shown
    constexpr int kSteps = 24;
    auto& w = m.workspace();
    const auto& s = profile.spec();
    const int W = target.width, H = target.height;
    // Where an image pixel is much smaller than a grid cell (LED grids), the field is smooth across
    // pixels and a subset of them (about 6 per cell) gives the same descent for a fraction of the
    // work; the result is judged on every pixel afterwards.
    // The error being reduced is where a halo or a too-dim backlight meets the target: smooth at the
    // PSF's scale, which is wider than a grid cell, so the descent also needs no more than about
    // 2^15 pixels (a projector's raster has near one cell per two pixels; every pixel there
    // made each step a full-resolution pass for no better a drive) — but one per 6 grid cells at
    // least: with fewer, most of a fine raster's elements see no sample, and the descent, never
    // stalling, takes all its steps over the whole grid (measured on the projector at 1920×1080).
    const double cells = double(m.gridWidth()) * m.gridHeight();
    const double maxSamples = std::max(double(1 << 15), cells / 6.0);
    const double pixelsPerCell = double(W) * H / cells;
    const int stride = std::max({1, static_cast<int>(std::sqrt(pixelsPerCell / 6.0)),
                                 static_cast<int>(std::sqrt(double(W) * H / maxSamples))});
    std::vector<float>& rel = w.relative;
    std::vector<float>& rms = w.rms;
    std::vector<float>& asked = w.asked;
    rel.resize(target.pixels());
    rms.resize(target.pixels());
    asked.resize(target.pixels());
    const double amb = s.ambient_cd_m2;
    const RelativeJnd jnd(floorL + amb, span);
    const PanelSteps steps(panelLevels);
    parallelFor(0, H, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
            if (y % stride) continue;
            for (int x = 0; x < W; x += stride) {
                const size_t i = static_cast<size_t>(y) * W + x;
                const float r = std::clamp(static_cast<float>((target.data[i] - amb - floorL) / span), 0.0f, 1.0f);
                float slope;
                asked[i] = jnd.index(r, &slope);
                rel[i] = r;
                rms[i] = slope * r / std::sqrt(12.0f);
            }
        }
    }, 16);
    const PixelLoss loss{m, rel, rms, asked, W, H, stride, tmin, tmax, jnd, steps};
    std::vector<float>& field = w.field;
    std::vector<float>& trial = w.trial;
    std::vector<float>& grad = w.grad;
    std::vector<float>& curv = w.curv;
    const float bound = static_cast<float>(1.0 - m.leak());
    const auto gradients = [&](std::vector<float>& g, std::vector<float>& h) { m.fieldAdjoint(w.cellGrad, w.cellCurv, field, g, h); };
    m.field(drive, field);
    double current = loss(field, &w.cellGrad, &w.cellCurv);
    if (current == 0) return true;
    gradients(grad, curv);
    double omega = 0.5, cap = 16;  // the first step from Seetzen's, at the halo's steep edge, overshoots at 1
    constexpr int kFirstCheck = 5, kCheckEvery = 3;  // the first check sets the pace (the mean can rise at first)
    bool checked = false;
    Estimate last{};
    for (int step = 0; step < kSteps; ++step) {
        trial.resize(drive.size());
        for (size_t e = 0; e < drive.size(); ++e)
            trial[e] = curv[e] > 0 ? std::clamp(roundHalfAway(std::clamp((drive[e] - static_cast<float>(omega) * grad[e] / (curv[e] * bound)) * maxB, -1.0f, maxB + 1)), 0.0f, maxB) / maxB
                                   : drive[e];
        m.field(trial, field);
        const double next = loss(field, &w.cellGrad, &w.cellCurv);
        if (next < current) {
            drive.swap(trial);
            const bool stalled = next > 0.995 * current;  // under 0.5 % a step: what is left is not worth a pass
            current = next;
            if (stalled) break;
            gradients(grad, curv);
            omega = std::min(omega * 2, cap);
        } else {
            cap = omega / 2;  // a step this long overshot: stay below it from now on
            omega = cap;
            if (omega < 1e-3) break;  // no step the backlight can show lowers the error further
        }
        if (step < kFirstCheck || (step - kFirstCheck) % kCheckEvery) continue;
        const Estimate now = promising(drive);
        const double checksLeft = double(kSteps - 1 - step) / kCheckEvery;
        const auto hopeless = [&](double gap, double before) { return gap > 0 && gap + (gap - before) * checksLeft > 0; };
        if (checked && !now.lower && (hopeless(now.p99Gap, last.p99Gap) || hopeless(now.meanGap, last.meanGap))) return false;
        checked = true;
        last = now;
    }
    return true;
}

// The GSDF index of a float luminance, for scoring every pixel of a frame without a logarithm: the
// float's exponent and top 11 mantissa bits pick a bin 2^-11 wide in ratio, across which j is linear
// in L (the mantissa is linear in L within a binade), from JndTable::index at the bins' edges;
// JndTable::index itself outside [lo, hi]. `error` bounds |ShownJnd − JndTable::index| on [lo, hi]:
// the largest gap at a bin's midpoint (where linear interpolation of a smooth curve is furthest off),
// doubled for margin. Built once per backlight model, in its workspace.
class ShownJnd {
public:
    ShownJnd(BacklightModel::Workspace& w, float lo, float hi) : at_(w.jndAt), step_(w.jndStep) {
        lo = std::max(lo, 1e-4f);  // below: the exact index (a table down to 0 would span every binade)
        const std::uint32_t first = std::bit_cast<std::uint32_t>(lo) >> kShift, last = std::bit_cast<std::uint32_t>(hi) >> kShift;
        const JndTable& table = jndTable();
        const auto edge = [](std::uint32_t bin) { return static_cast<double>(std::bit_cast<float>(bin << kShift)); };
        first_ = first;
        bins_ = last - first + 1;
        if (w.jndFirstBin != first || at_.size() != last - first + 2) {
            at_.resize(last - first + 2);
            step_.resize(last - first + 1);
            for (std::uint32_t k = first; k <= last + 1; ++k) at_[k - first] = table.index(edge(k));
            w.jndFirstBin = first;
            double worst = 0;
            for (std::uint32_t k = first; k <= last; ++k) {
                step_[k - first] = static_cast<float>(at_[k - first + 1] - at_[k - first]);
                const float mid = std::bit_cast<float>((k << kShift) | (1u << (kShift - 1)));
                worst = std::max(worst, std::abs((*this)(mid) - table.index(mid)));
            }
            // kept beside the table: the last entry of step_ is past the range and never read for it
            step_.push_back(static_cast<float>(2 * worst + 1e-9));
        }
        error = step_.back();
    }
    double operator()(float L) const {
        const std::uint32_t bits = std::bit_cast<std::uint32_t>(L), k = (bits >> kShift) - first_;
        if (k >= bins_) return jndTable().index(L);  // outside the table (a negative float's bits land here too)
        return at_[k] + static_cast<float>(bits & kMask) * (1.0f / (kMask + 1)) * step_[k];
    }
    float error = 0;

private:
    static constexpr int kShift = 12;
    static constexpr std::uint32_t kMask = (1u << kShift) - 1;
    std::vector<double>& at_;
    std::vector<float>& step_;
    std::uint32_t first_ = 0, bins_ = 0;
};

}  // namespace

const char* toString(FactorizationMethod m) { return m == FactorizationMethod::Seetzen ? "seetzen" : "jnd-optimal"; }

FactorizationMethod parseFactorizationMethod(const std::string& text) {
    if (text == "jnd-optimal") return FactorizationMethod::JndOptimal;
    if (text == "seetzen") return FactorizationMethod::Seetzen;
    throw InputError("factorization '" + text + "'; expected jnd-optimal or seetzen");
}

Factorization factorizeDualModulation(const Image& target, const DisplayProfile& profile, const BacklightModel& m,
                                      int iterations, FactorizationMethod method) {
    Factorization f;
    factorizeDualModulation(target, profile, m, iterations, f, method);
    return f;
}

void factorizeDualModulation(const Image& target, const DisplayProfile& profile, const BacklightModel& m, int iterations,
                             Factorization& f, FactorizationMethod method) {
    f.method = method;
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
    // relativeLight is monotone, so the pool takes the largest luminance and converts it once per
    // cell: the same value as the largest of the converted pixels, without a conversion per pixel.
    need.assign(static_cast<size_t>(gw) * gh, -std::numeric_limits<float>::infinity());
    std::vector<int> rowStart(gh + 1, H);
    for (int y = H - 1; y >= 0; --y) rowStart[m.gridY(y)] = y;
    for (int gy = gh - 1; gy >= 0; --gy) rowStart[gy] = std::min(rowStart[gy], rowStart[gy + 1]);
    parallelFor(0, gh, [&](std::ptrdiff_t g0, std::ptrdiff_t g1) {
        for (int y = rowStart[g0]; y < rowStart[g1]; ++y) {
            float* row = &need[static_cast<size_t>(m.gridY(y)) * gw];
            const float* in = &target.data[static_cast<size_t>(y) * W];
            for (int x = 0; x < W; ++x) {
                float& n = row[m.gridX(x)];
                n = std::max(n, in[x]);  // a NaN pixel is passed over, as a NaN relative light was
            }
        }
        for (std::ptrdiff_t g = g0 * gw; g < g1 * gw; ++g) need[g] = relativeLight(need[g]);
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

    const PanelTable panel(profile);
    const float tmin = panel.t.front(), tmax = panel.t.back();
    const int maxB = (1 << s.backlight->drive_bits) - 1;
    std::vector<size_t> hiCount(H, 0), loCount(H, 0);
    bool lower = false;
    double p99Mine = 0, p99Theirs = 0, meanMine = 0, meanTheirs = 0;  // the last comparison's figures
    // jnd-optimal's choice, taken in the pass that splits its backlight: per row the JND error sums and
    // maxima of what each backlight shows (added in row order: the same for any thread count), and
    // their histograms (counts: the same in any merge order).
    std::vector<double> sumMine(H, 0.0), sumTheirs(H, 0.0), maxMine(H, 0.0), maxTheirs(H, 0.0);
    std::vector<size_t> counted(H, 0);
    JndErrorHistogram histMine, histTheirs;
    std::mutex merge;
    const float spanF = static_cast<float>(span), baseF = static_cast<float>(base);
    // 3. Quantize the drives (rounding up keeps the field at or above what was solved), and compute
    //    the field the display will really produce.
    const auto quantize = [&](const std::vector<float>& d, std::vector<std::uint16_t>& backlight, std::vector<float>& gridField) {
        backlight.resize(d.size());
        std::vector<float>& quantized = w.quantized;
        quantized.resize(d.size());
        for (size_t e = 0; e < d.size(); ++e) {
            const auto q = static_cast<std::uint16_t>(std::clamp(std::ceil(d[e] * maxB - 1e-4f), 0.0f, float(maxB)));
            backlight[e] = q;
            quantized[e] = float(q) / maxB;
        }
        m.field(quantized, gridField);
    };
    // 4. LCD compensation: t = r / B, clamped to the panel's range, to the nearest DDL, into
    //    `panelDrive` with the clipped pixels counted. With a rival (Seetzen's split of the same
    //    target) and a JND index, also score both against the target as compareInJnd would (the same
    //    per-pixel luminance as simulateDualModulation) and set `lower`: whether this one's p99 and
    //    mean are no higher. With stride > 1 only that, on every stride-th pixel of every stride-th
    //    row: an estimate, for a quick refusal, that writes no panel drive.
    const auto compensate = [&](auto scoring, const std::vector<float>& gridField, std::vector<std::uint16_t>& panelDrive,
                                const Factorization* rival, const ShownJnd* jnd, int stride) {
        constexpr bool kScore = decltype(scoring)::value;  // a loop of its own for the plain split
        const int pitch = kScore ? stride : 1;
        if (pitch == 1) panelDrive.resize(target.pixels());
        // The tabulated index is off by at most jnd->error per luminance: scoring this split's errors
        // 2·error higher and the rival's 2·error lower makes "no higher" hold for the exact figures too.
        const double margin = jnd ? 2.0 * jnd->error : 0.0;
        parallelFor(0, H, [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
            std::optional<JndErrorHistogram> hm, ht;
            if constexpr (kScore) {
                hm.emplace();
                ht.emplace();
            }
            for (std::ptrdiff_t y = y0; y < y1; ++y) {
                hiCount[y] = loCount[y] = 0;
                counted[y] = 0;
                if (y % pitch) continue;
                double sm = 0, st = 0, mm = 0, mt = 0;
                size_t scored = 0;
                for (int x = 0; x < W; x += pitch) {
                    const size_t i = static_cast<size_t>(y) * W + x;
                    const float B = m.sample(gridField, x, static_cast<int>(y));
                    const float r = relativeLight(target.data[i]);
                    float t = r / std::max(B, 1e-9f);
                    if (pitch == 1) {
                        if (t > tmax * 1.0005f) ++hiCount[y];
                        // Halo: even a closed panel lets more through than asked, by over 0.1% at the eye.
                        else if ((B * tmin - r) * span > 1e-3 * (r * span + base)) ++loCount[y];
                    }
                    t = std::clamp(t, tmin, tmax);
                    const std::uint16_t ddl = panel.nearest(t);
                    if (pitch == 1) panelDrive[i] = ddl;
                    if constexpr (!kScore) continue;
                    if (!std::isfinite(target.data[i])) continue;  // compareInJnd does not score it
                    ++scored;
                    const float a = baseF + spanF * B * panel.t[ddl];
                    const float b = baseF + spanF * m.sample(rival->field, x, static_cast<int>(y)) * panel.t[rival->panel_drive[i]];
                    const double j = (*jnd)(target.data[i]);
                    const double ea = std::abs((*jnd)(a) - j) + margin;
                    const double eb = std::max(0.0, (a == b ? ea - margin : std::abs((*jnd)(b) - j)) - margin);
                    hm->add(ea);
                    ht->add(eb);
                    sm += ea;
                    st += eb;
                    mm = std::max(mm, ea);
                    mt = std::max(mt, eb);
                }
                sumMine[y] = sm;
                sumTheirs[y] = st;
                maxMine[y] = mm;
                maxTheirs[y] = mt;
                counted[y] = scored;
            }
            if constexpr (kScore) {
                std::lock_guard lock(merge);
                histMine.merge(*hm);
                histTheirs.merge(*ht);
            }
        }, 16);
        size_t high = 0, low = 0;
        for (int y = 0; y < H; ++y) {
            high += hiCount[y];
            low += loCount[y];
        }
        if (kScore) {
            double sm = 0, st = 0, mm = 0, mt = 0;
            size_t n = 0;
            for (int y = 0; y < H; ++y) {
                n += counted[y];
                sm += sumMine[y];
                st += sumTheirs[y];
                mm = std::max(mm, maxMine[y]);
                mt = std::max(mt, maxTheirs[y]);
            }
            lower = histMine.p99(n, mm) <= histTheirs.p99(n, mt) && sm <= st;
            p99Mine = histMine.p99(n, mm);
            p99Theirs = histTheirs.p99(n, mt);
            meanMine = sm / double(std::max<size_t>(n, 1));
            meanTheirs = st / double(std::max<size_t>(n, 1));
            histMine = JndErrorHistogram();
            histTheirs = JndErrorHistogram();
        }
        return std::pair{high, low};
    };
    f.kept_seetzen = false;
    quantize(drive, f.backlight_drive, f.field);
    std::tie(f.clipped_high, f.clipped_low) = compensate(std::false_type{}, f.field, f.panel_drive, nullptr, nullptr, 1);
    if (method == FactorizationMethod::Seetzen) return;
    // Compute only what a scene needs: where Seetzen's leaves at most kNegligibleClipped of the pixels
    // clipped, its p99 is set by pixels the panel compensates (rounding error only, under a JND on
    // the paper's displays) and there is no halo for the descent to trade against.
    constexpr double kNegligibleClipped = 0.005;
    f.kept_seetzen = true;
    if (double(f.clipped_high + f.clipped_low) <= kNegligibleClipped * double(target.pixels())) return;
    const ShownJnd jnd(w, std::min(baseF, static_cast<float>(profile.minLuminance().cd_m2)),
                       std::max(baseF + spanF, static_cast<float>(profile.maxLuminance().cd_m2)));
    constexpr int kEstimateStride = 4;
    const auto promising = [&](const std::vector<float>& d) {
        quantize(d, w.optBacklight, w.optField);
        compensate(std::true_type{}, w.optField, w.optPanel, &f, &jnd, kEstimateStride);
        return Estimate{lower, p99Mine - p99Theirs, meanMine - meanTheirs};
    };
    if (!optimizeDrive(target, profile, m, floorL, span, panel.t, drive, promising)) return;
    quantize(drive, w.optBacklight, w.optField);
    // The descent's drives, as the backlight takes them, are Seetzen's: so is the split.
    if (w.optBacklight == f.backlight_drive) {
        f.kept_seetzen = false;
        return;
    }
    // Σ e⁴ is not the p99: where few pixels clip, spreading their error over more pixels lowers the
    // sum and can raise the p99. What the display shows decides (compareInJnd's figures, as the
    // report measures). A sample of every 4th pixel of every 4th row costs a sixteenth of the exact
    // comparison and refuses most results that are not better; only a result it accepts is split
    // and checked on every pixel, in one pass, so a kept result is never worse than Seetzen's.
    compensate(std::true_type{}, w.optField, w.optPanel, &f, &jnd, kEstimateStride);
    if (!lower) return;
    const auto [high, low] = compensate(std::true_type{}, w.optField, w.optPanel, &f, &jnd, 1);
    if (!lower) return;
    f.backlight_drive.swap(w.optBacklight);
    f.field.swap(w.optField);
    f.panel_drive.swap(w.optPanel);
    f.clipped_high = high;
    f.clipped_low = low;
    f.kept_seetzen = false;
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
