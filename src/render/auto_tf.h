#pragma once
// Transfer functions made from the data (paper §3.2 and §4): the JND-space linear ramp, JND-space
// histogram equalization (data space for sum, image space for max) and automatic focus+context.
#include "hdr/display/display_profile.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"
#include "render/volume_renderer.h"

#include <optional>

namespace hdrvr {

// The paper's baseline: level linear in JND from 0 at `lo` to `top` at `hi` (constant beyond).
TransferFunction linearRamp(Operand operand, double lo, double hi, double top);
// Over the operand's range (padding excluded), 0 … the display's jnd_steps.
TransferFunction linearRamp(const DerivedFields& fields, Operand operand, const DisplayProfile& profile);

// Histogram equalization in JND space: level(x) = top · (C(x) − C₀)/(N − C₀), where C is the cumulative
// histogram (C₀ its first bin), so the population is spread uniformly over the display's JND levels.
// Control points at the bin edges; flat runs keep only their ends. Degenerate histograms: all data in
// one bin (a constant volume) gives the constant level `top`; a two-valued volume gives 0 for the lower
// and `top` for the upper value. An empty histogram gives the constant 0.
PiecewiseLinear equalizeHistogram(const Histogram& h, double top);

// Data space (for the sum operators): the histogram of the operand over non-padding voxels.
TransferFunction jndHistogramEqualize(const DerivedFields& fields, Operand operand, const DisplayProfile& profile,
                                      int bins = 256);
// Image space (for the max operators): the histogram of the projected maxima of a max render (pixels
// that hit the volume). Exact: max commutes with the monotone TF this returns, so
// applyMaxTf(render, bind(tf)) is the max render with the equalized TF.
TransferFunction jndHistogramEqualizeProjected(const RenderResult& maxRender, Operand operand,
                                               const DisplayProfile& profile, int bins = 256);
Histogram projectedHistogram(const RenderResult& maxRender, int bins = 256);

// A curve with few control points that a user can edit, close to an exact one (an equalization has a
// point per histogram bin, ~250). The points kept are a subset of `exact`'s, ends included, chosen to
// minimise the largest level difference: the optimal min-max polygonal approximation with vertices
// restricted to the input's (Imai and Iri 1986, "Computational-geometric methods for polygonal
// approximations of a curve"), solved by dynamic programming over the chord errors, O(n² · maxPoints).
// Both curves are piecewise linear, so their difference is largest at one of `exact`'s points and
// max_jnd is exact; mean_jnd is the exact mean of |difference| over exact's x range (uniform in x).
// The errors are in the curve's y unit: JND for a level TF.
struct SimplifiedCurve {
    PiecewiseLinear curve;
    double max_jnd = 0, mean_jnd = 0;
};
SimplifiedCurve simplifyCurve(const PiecewiseLinear& exact, int maxPoints);
// The largest and the mean |a − b| over [lo, hi] (uniform in x), exact for piecewise-linear curves.
struct CurveDifference {
    double max = 0, mean = 0;
};
CurveDifference curveDifference(const PiecewiseLinear& a, const PiecewiseLinear& b, double lo, double hi);
// The editable equalization the viewer offers: at most this many control points.
inline constexpr int kEditableTfPoints = 16;

// DVR (the paper equalizes only for the sum and max operators; for DVR it gives no automatic TF): two
// Otsu thresholds of the value histogram — t1 over all voxels (background | object: air | tissue for
// CT), t2 over the voxels above t1 (soft | dense: tissue | bone) — give a faint veil for [t1, t2)
// (veil_fraction of the JND budget, reached a quarter of the way from t1 to t2, so boundaries
// rather than the whole object show) and, above t2, levels from the veil to the top equalized over
// the voxels above t2 (the visible dense structures share the JNDs by population). Like the
// equalizations it has a point per histogram bin; simplifyCurve makes it editable.
struct DvrAutoTf {
    TransferFunction tf;
    double t1 = 0, t2 = 0;  // the two thresholds (value units)
};
DvrAutoTf dvrAutoTf(const DerivedFields& fields, const DisplayProfile& profile, double veil_fraction = 0.12);

// A closed range of the value (value units: HU for CT in HU).
struct ValueRange {
    double lo = 0, hi = 0;
    bool operator==(const ValueRange&) const = default;
};

// The focus dvrAutoTf's thresholds suggest: the dense class, [t2, the value histogram's top] (bone
// and contrast for CT in HU). Nullopt when the histogram has no two classes above the background.
std::optional<ValueRange> otsuFocusRange(const DerivedFields& fields);

struct FocusContextOptions {
    double budget_jnd = 400;  // JNDs reserved for context (paper §4: 400 of the projector's 962)
    // The focus chosen by value: voxels in [lo, hi] are the focus, at the user TF's levels mapped into
    // budget … jnd_steps (where the user TF is 0 the focus is at the budget, still above all context),
    // every other value is context. Unset: the paper's choice, the focus is where the user TF is
    // non-zero. A focus at level 0 (budget 0 and the user TF 0 there) shows as context.
    std::optional<ValueRange> focus_range;
    // Gradient magnitude range mapped to 0 … budget (value units/mm). Unset: from the gradient histogram,
    // lo = Otsu's threshold (separates homogeneous voxels from boundaries), hi = its 99.5th percentile.
    std::optional<double> gradient_lo, gradient_hi;
    // Choose the budget from the gradient histogram instead: the fraction of non-padding voxels above
    // the Otsu threshold (the boundary voxels) times jnd_steps, clamped to 10 … 50 % of jnd_steps.
    bool budget_from_histogram = false;
    // Context levels by equalizing the gradient histogram over [lo, hi] into 0 … budget instead of the
    // two-point linear segment.
    bool equalize_context = false;
};

struct ContextGradientRange {
    double lo = 0, hi = 1;          // value units/mm
    double boundary_fraction = 0;   // of non-padding voxels, gradient above lo
};
// Otsu's threshold and the 99.5th percentile of a gradient histogram.
ContextGradientRange contextGradientRange(const Histogram& gradient);

// Paper §4: the non-zero part of `user` (a TF over the value) is mapped linearly from 0 … jnd_steps into
// budget … jnd_steps (focus); where it is zero the context TF over the gradient magnitude applies,
// 0 … budget. With options.focus_range the focus is that range instead (see there). Throws InputError
// when `user` is not over the value, is zero everywhere (without a focus range), the focus range is not
// finite with lo < hi, or the budget is not in [0, jnd_steps).
TransferFunction focusContextRemap(const TransferFunction& user, const DerivedFields& fields,
                                   const DisplayProfile& profile, const FocusContextOptions& options = {});

}  // namespace hdrvr
