#pragma once
// Transfer functions in JND space (paper §3) and their binding to one display.
//
// A TransferFunction maps an operand value (operators.h) to a target *perceived level*: JNDs above
// the display's black, 0 … jnd_max − jnd_min (DisplayProfile::luminanceAtLevel). Chroma comes only from
// two optional TFs for CIE L*a*b* a* and b* (paper §3.1.1); luminance only from the JND level.
//
// bind() turns it into what the renderer integrates (RenderTables), per operator:
//  - sum (paper §3.2): the level goes through the GSDF once, e(x) = L(level(x)) − L_black (cd/m² above
//    black); a pixel is L_black + (1/D_ref)·∫ e ds. Normalisation by the reference length D_ref (mm):
//    a ray that crosses D_ref mm of a material at level ℓ shows exactly level ℓ. D_ref defaults to the
//    volume's box diagonal, the longest chord any ray can have: a pixel can then never exceed the TF's
//    top level, so the image lands in the display's range without clipping, for every view.
//    (SumNormalization::ImageMax instead scales the image so its brightest pixel is at the TF's top.)
//  - max (MIP): the renderer projects the maximum of the operand along each ray and applies the TF to
//    it: pixel = L(level(max x)). For a monotone TF this is the maximum of the per-sample luminance,
//    and it makes image-space histogram equalization exact (auto_tf.h).
//  - DVR (paper Eq. 1–4): emission–absorption with emission proportional to extinction,
//    C(x) = σ(x)·L_A where L_A = L_peak − L_black (the paper's C·ρ and τ·ρ with C/τ = L_A). A homogeneous
//    slab of thickness D then shows L_black + L_A·(1 − exp(−σD)) (Eq. 2), so the extinction that makes
//    a slab of the reference thickness D_ref reach level ℓ is the logarithmic mapping of Eq. 4:
//        σ(x) = −ln(1 − (L(ℓ(x)) − L_black)/L_A) / D_ref   [1/mm].
//    At the peak this diverges. Targets are capped at peak_margin_jnd (default 1e-3 JND) below the
//    display's top level: σ stays finite (σ_cap ≈ 12/D_ref on the 2700 cd/m² projector) and a target at
//    or above the cap is missed by at most peak_margin_jnd. bind() counts the capped table nodes.
//    Level 0 gives σ = 0 exactly (black, fully transparent).
//
// Focus+context (paper §4, auto_tf.h focusContextRemap): a TF with `context` set shows the focus TF
// where level(x) > 0 and, where it is 0, the context TF over the gradient magnitude.
#include "hdr/display/display_profile.h"
#include "render/operators.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

class DerivedFields;

struct ControlPoint {
    double x = 0;  // operand value
    double y = 0;  // JND level (level TFs) or a*/b* (chroma TFs)
    bool operator==(const ControlPoint&) const = default;
};

// Piecewise linear through points sorted by x (equal x allowed: a step), constant beyond the ends;
// no points evaluates to 0.
struct PiecewiseLinear {
    std::vector<ControlPoint> points;
    double operator()(double x) const;
    bool empty() const { return points.empty(); }
    // Throws InputError naming `what` when a point is not finite or x decreases.
    void validate(const std::string& what) const;
    bool operator==(const PiecewiseLinear&) const = default;
};

struct ContextTf {
    PiecewiseLinear gradient_level;  // gradient magnitude (value units/mm) → level, 0 … budget
    double budget = 400;             // JNDs reserved for context (paper §4)
    bool operator==(const ContextTf&) const = default;
};

struct TransferFunction {
    Operand operand = Operand::Value;
    PiecewiseLinear level;  // operand → JND level above black
    std::optional<PiecewiseLinear> a_star, b_star;
    std::optional<ContextTf> context;
    bool hasChroma() const { return a_star.has_value() || b_star.has_value(); }
    bool operator==(const TransferFunction&) const = default;
};

enum class SumNormalization { ReferenceLength, ImageMax };

struct BindOptions {
    double reference_mm = 0;  // D_ref; 0 = default (DVR 10 mm, sum the volume's box diagonal)
    int table_size = 4096;    // nodes over the operand's range
    double peak_margin_jnd = 1e-3;
    SumNormalization sum_normalization = SumNormalization::ReferenceLength;
};

// Hot lookups of the ray casters' inner loops: GCC otherwise declines to inline them (measured: a
// fifth of a pre-integrated DVR frame went to the calls).
#if defined(__GNUC__)
#define HDRVR_HOT_INLINE [[gnu::always_inline]] inline
#define HDRVR_HOT_LAMBDA __attribute__((always_inline))  // after a lambda's parameter list
#else
#define HDRVR_HOT_INLINE inline
#define HDRVR_HOT_LAMBDA
#endif

// Tabulated piecewise-linear function on nodes x0 + i·dx, i = 0 … n−1, clamped beyond the ends.
struct Table1D {
    double x0 = 0, dx = 1;
    std::vector<float> y;
    HDRVR_HOT_INLINE double at(double x) const {
        const double u = (x - x0) / dx;
        if (!(u > 0)) return y.front();
        const double last = double(y.size() - 1);
        if (u >= last) return y.back();
        const size_t i = static_cast<size_t>(u);
        const double f = u - double(i);
        return y[i] + f * (double(y[i + 1]) - y[i]);
    }
};

// The antiderivative of a Table1D's piecewise-linear function (exact), for pre-integration.
struct IntegralTable {
    double x0 = 0, dx = 1;
    std::vector<double> F;  // F at the nodes
    std::vector<float> q;   // the integrand at the nodes
    HDRVR_HOT_INLINE double at(double x) const {
        const double u = (x - x0) / dx;
        const size_t n = F.size();
        if (!(u > 0)) return F.front() + (x - x0) * q.front();
        if (u >= double(n - 1)) return F.back() + (x - (x0 + dx * double(n - 1))) * q.back();
        const size_t i = static_cast<size_t>(u);
        const double f = u - double(i);
        return F[i] + dx * (q[i] * f + (double(q[i + 1]) - q[i]) * f * f * 0.5);
    }
    // Mean of the integrand over [a, b] (exact for the tabulated function); the point value if a ≈ b.
    double mean(double a, double b) const { return mean(a, at(a), b, at(b)); }
    // The same, given Fa = at(a) and Fb = at(b) (a ray march has F at the front of a step from the
    // step before it, so it evaluates the antiderivative once per step).
    HDRVR_HOT_INLINE double mean(double a, double Fa, double b, double Fb) const {
        const double d = b - a;
        if (std::abs(d) < 1e-6 * dx) {
            const double u = std::clamp((0.5 * (a + b) - x0) / dx, 0.0, double(q.size() - 1));
            const size_t i = std::min(static_cast<size_t>(u), q.size() - 2);
            const double f = u - double(i);
            return q[i] + f * (double(q[i + 1]) - q[i]);
        }
        return (Fb - Fa) / d;
    }
};

struct RenderTables {
    Operator op = Operator::Dvr;
    OperatorKind kind = OperatorKind::Dvr;
    Operand operand = Operand::Value;
    double jnd_min = 0;       // the display's jnd_min (GSDF index of its black at the eye)
    double level_max = 0;     // jnd_max − jnd_min
    int jnd_steps = 0;
    double black_cd_m2 = 0;   // L_black: minLuminance (black + ambient)
    double peak_cd_m2 = 0;    // maxLuminance
    double above_black_cd_m2 = 0;  // L_A
    double reference_mm = 0;  // D_ref used
    SumNormalization sum_normalization = SumNormalization::ReferenceLength;

    PiecewiseLinear level_tf;  // the TF itself (max applies it exactly per pixel)
    Table1D level;             // level per node (plots, reports)
    // DVR: σ (1/mm); sum: e (cd/m² above black); max: absolute luminance (cd/m²).
    Table1D quantity;
    IntegralTable quantity_integral;  // pre-integration (Engel et al. 2001) of `quantity`
    std::vector<int> nonzero_prefix;  // nonzero_prefix[i] = number of nodes < i with quantity > 0

    bool chroma = false;
    Table1D a_star, b_star;
    IntegralTable qa_integral, qb_integral;  // ∫quantity·a*, ∫quantity·b* for pre-integration

    bool context = false;  // focus+context: quantity over gradient where the focus quantity is 0
    Table1D context_quantity;
    std::vector<int> context_nonzero_prefix;

    double cap_target_cd_m2 = 0;  // DVR: the largest luminance above black a slab of D_ref is sent to
    double sigma_cap = 0;      // DVR: the largest σ bind() gives (1/mm)
    size_t capped_nodes = 0;   // DVR: nodes whose target was at or above the peak cap

    double luminanceAtLevel(double level) const;  // GSDF, clamped to 0 … level_max
    double levelOf(double L_cd_m2) const;        // perceived level of a luminance (fast table)
    // Whether any node of the quantity in the operand range [lo, hi] is non-zero (skipping).
    bool anyNonzero(double lo, double hi) const;
    bool contextAnyNonzero(double lo, double hi) const;
    // DVR: the extinction (1/mm) that takes a slab of D_ref to `level` (with the peak cap).
    double extinctionForLevel(double level) const;
};

// Throws InputError when a TF is malformed (non-finite, x decreasing, levels < 0), when the operand
// does not match the operator, or focus+context is asked of a max operator.
RenderTables bind(const TransferFunction& tf, const DisplayProfile& profile, Operator op,
                  const DerivedFields& fields, const BindOptions& options = {});

// The box diagonal of the volume in mm (the default sum reference length).
double volumeDiagonalMm(const DerivedFields& fields);

}  // namespace hdrvr
