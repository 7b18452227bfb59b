#include "render/transfer_function.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "render/derived_fields.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {

double PiecewiseLinear::operator()(double x) const {
    if (points.empty()) return 0.0;
    if (!(x > points.front().x)) return points.front().y;
    if (x >= points.back().x) return points.back().y;
    // First point with p.x > x; its predecessor has p.x <= x.
    const auto it = std::upper_bound(points.begin(), points.end(), x,
                                     [](double v, const ControlPoint& p) { return v < p.x; });
    const ControlPoint& b = *it;
    const ControlPoint& a = *(it - 1);
    if (b.x <= a.x) return b.y;
    return a.y + (x - a.x) * (b.y - a.y) / (b.x - a.x);
}

void PiecewiseLinear::validate(const std::string& what) const {
    for (size_t i = 0; i < points.size(); ++i) {
        if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y))
            throw InputError(what + ": control point " + std::to_string(i) + " is not finite; expected finite x and y");
        if (i > 0 && points[i].x < points[i - 1].x)
            throw InputError(what + ": control point " + std::to_string(i) + " has x " + std::to_string(points[i].x) +
                             " below the previous " + std::to_string(points[i - 1].x) + "; expected x non-decreasing");
    }
}

double RenderTables::luminanceAtLevel(double lvl) const {
    return gsdfLuminance({jnd_min + std::clamp(lvl, 0.0, level_max)}).cd_m2;
}

double RenderTables::levelOf(double L) const { return jndTable().index(L) - jnd_min; }

double RenderTables::extinctionForLevel(double lvl) const {
    if (!(lvl > 0)) return 0.0;  // black: exactly transparent (not the GSDF round trip's 1e-19)
    const double T = std::max(0.0, luminanceAtLevel(lvl) - black_cd_m2);
    const double capped = std::min(T, cap_target_cd_m2);
    return -std::log1p(-capped / above_black_cd_m2) / reference_mm;
}

namespace {

bool anyIn(const std::vector<int>& prefix, double x0, double dx, double lo, double hi) {
    if (prefix.empty()) return false;
    const int n = static_cast<int>(prefix.size()) - 1;  // nodes
    const int i0 = std::clamp(static_cast<int>(std::floor((lo - x0) / dx)), 0, n - 1);
    const int i1 = std::clamp(static_cast<int>(std::ceil((hi - x0) / dx)), 0, n - 1);
    return prefix[i1 + 1] - prefix[i0] > 0;
}

std::vector<int> prefixOf(const Table1D& t) {
    std::vector<int> p(t.y.size() + 1, 0);
    for (size_t i = 0; i < t.y.size(); ++i) p[i + 1] = p[i] + (t.y[i] > 0 ? 1 : 0);
    return p;
}

IntegralTable integralOf(double x0, double dx, std::vector<float> q) {
    IntegralTable t;
    t.x0 = x0;
    t.dx = dx;
    t.F.assign(q.size(), 0.0);
    for (size_t i = 1; i < q.size(); ++i) t.F[i] = t.F[i - 1] + dx * 0.5 * (double(q[i - 1]) + q[i]);
    t.q = std::move(q);
    return t;
}

void checkLevels(const PiecewiseLinear& p, const std::string& what) {
    p.validate(what);
    for (size_t i = 0; i < p.points.size(); ++i)
        if (p.points[i].y < 0)
            throw InputError(what + ": control point " + std::to_string(i) + " has level " +
                             std::to_string(p.points[i].y) + " JND; expected >= 0 JND above black");
}

}  // namespace

bool RenderTables::anyNonzero(double lo, double hi) const {
    return anyIn(nonzero_prefix, quantity.x0, quantity.dx, lo, hi);
}

bool RenderTables::contextAnyNonzero(double lo, double hi) const {
    return anyIn(context_nonzero_prefix, context_quantity.x0, context_quantity.dx, lo, hi);
}

double volumeDiagonalMm(const DerivedFields& fields) {
    const auto& v = fields.volume();
    double s = 0;
    for (int d = 0; d < 3; ++d) s += std::pow(v.dims[d] * v.spacing_mm[d], 2);
    return std::sqrt(s);
}

RenderTables bind(const TransferFunction& tf, const DisplayProfile& profile, Operator op,
                  const DerivedFields& fields, const BindOptions& options) {
    RenderTables t;
    t.op = op;
    t.kind = kindOf(op);
    t.operand = tf.operand;
    if (tf.operand != operandOf(op))
        throw InputError(std::string("transfer function: operand '") + toString(tf.operand) + "' does not match operator '" +
                         toString(op) + "', which needs '" + toString(operandOf(op)) + "'");
    if (tf.context && t.kind == OperatorKind::Max)
        throw InputError(std::string("transfer function: focus+context applies to dvr and sum operators, not '") +
                         toString(op) + "'");
    if (options.table_size < 2 || options.table_size > (1 << 20))
        throw InputError("bind: table size " + std::to_string(options.table_size) + "; expected 2 … 2^20 nodes");
    if (!(options.peak_margin_jnd > 0) || options.peak_margin_jnd > 10)
        throw InputError("bind: peak margin " + std::to_string(options.peak_margin_jnd) + " JND; expected (0, 10] JND");
    if (!(options.reference_mm >= 0) || !std::isfinite(options.reference_mm))
        throw InputError("bind: reference length " + std::to_string(options.reference_mm) + " mm; expected >= 0 mm");
    checkLevels(tf.level, "transfer function level");
    if (tf.a_star) tf.a_star->validate("transfer function a*");
    if (tf.b_star) tf.b_star->validate("transfer function b*");
    if (tf.context) checkLevels(tf.context->gradient_level, "context transfer function");

    t.jnd_min = profile.jndMin().value;
    t.level_max = profile.jndMax().value - profile.jndMin().value;
    t.jnd_steps = profile.jndSteps();
    t.black_cd_m2 = profile.minLuminance().cd_m2;
    t.peak_cd_m2 = profile.maxLuminance().cd_m2;
    t.above_black_cd_m2 = t.peak_cd_m2 - t.black_cd_m2;
    t.sum_normalization = options.sum_normalization;
    t.reference_mm = options.reference_mm > 0 ? options.reference_mm
                     : t.kind == OperatorKind::Dvr ? 10.0
                                                   : volumeDiagonalMm(fields);
    t.level_tf = tf.level;
    t.cap_target_cd_m2 = t.luminanceAtLevel(t.level_max - options.peak_margin_jnd) - t.black_cd_m2;

    const Field& f = fields.field(tf.operand);
    const int n = options.table_size;
    const double lo = f.min, hi = f.max > f.min ? f.max : f.min + 1.0;
    const double dx = (hi - lo) / (n - 1);

    auto quantityOf = [&](double lvl, size_t& capped) -> float {
        switch (t.kind) {
            case OperatorKind::Dvr: {
                const double T = std::max(0.0, t.luminanceAtLevel(lvl) - t.black_cd_m2);
                if (T >= t.cap_target_cd_m2 && lvl > 0) ++capped;
                return static_cast<float>(t.extinctionForLevel(lvl));
            }
            case OperatorKind::Sum:
                return lvl > 0 ? static_cast<float>(std::max(0.0, t.luminanceAtLevel(lvl) - t.black_cd_m2)) : 0.0f;
            case OperatorKind::Max: return static_cast<float>(lvl > 0 ? t.luminanceAtLevel(lvl) : t.black_cd_m2);
        }
        return 0.0f;
    };

    t.level.x0 = t.quantity.x0 = lo;
    t.level.dx = t.quantity.dx = dx;
    t.level.y.resize(n);
    t.quantity.y.resize(n);
    for (int i = 0; i < n; ++i) {
        const double x = lo + dx * i;
        const double lvl = std::clamp(tf.level(x), 0.0, t.level_max);
        t.level.y[i] = static_cast<float>(lvl);
        t.quantity.y[i] = quantityOf(lvl, t.capped_nodes);
    }
    t.sigma_cap = t.kind == OperatorKind::Dvr ? t.extinctionForLevel(t.level_max) : 0.0;
    t.nonzero_prefix = prefixOf(t.quantity);
    t.quantity_integral = integralOf(lo, dx, t.quantity.y);

    if (tf.hasChroma()) {
        t.chroma = true;
        for (auto* tab : {&t.a_star, &t.b_star}) {
            tab->x0 = lo;
            tab->dx = dx;
            tab->y.resize(n);
        }
        std::vector<float> qa(n), qb(n);
        for (int i = 0; i < n; ++i) {
            const double x = lo + dx * i;
            t.a_star.y[i] = static_cast<float>(tf.a_star ? (*tf.a_star)(x) : 0.0);
            t.b_star.y[i] = static_cast<float>(tf.b_star ? (*tf.b_star)(x) : 0.0);
            qa[i] = t.quantity.y[i] * t.a_star.y[i];
            qb[i] = t.quantity.y[i] * t.b_star.y[i];
        }
        t.qa_integral = integralOf(lo, dx, std::move(qa));
        t.qb_integral = integralOf(lo, dx, std::move(qb));
    }

    if (tf.context) {
        t.context = true;
        const Field& g = fields.field(Operand::Gradient);
        const double glo = g.min, ghi = g.max > g.min ? g.max : g.min + 1.0;
        const double gdx = (ghi - glo) / (n - 1);
        t.context_quantity.x0 = glo;
        t.context_quantity.dx = gdx;
        t.context_quantity.y.resize(n);
        for (int i = 0; i < n; ++i) {
            const double lvl = std::clamp(tf.context->gradient_level(glo + gdx * i), 0.0, t.level_max);
            size_t ignored = 0;
            t.context_quantity.y[i] = quantityOf(lvl, ignored);
        }
        t.context_nonzero_prefix = prefixOf(t.context_quantity);
    }
    return t;
}

}  // namespace hdrvr
