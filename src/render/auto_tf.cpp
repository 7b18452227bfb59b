#include "render/auto_tf.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hdrvr {

TransferFunction linearRamp(Operand operand, double lo, double hi, double top) {
    TransferFunction tf;
    tf.operand = operand;
    if (!(hi > lo)) hi = lo + 1.0;
    tf.level.points = {{lo, 0.0}, {hi, top}};
    return tf;
}

TransferFunction linearRamp(const DerivedFields& fields, Operand operand, const DisplayProfile& profile) {
    const Field& f = fields.field(operand);
    return linearRamp(operand, f.min, f.max, profile.jndSteps());
}

PiecewiseLinear equalizeHistogram(const Histogram& h, double top) {
    PiecewiseLinear p;
    if (h.total == 0 || h.counts.empty()) {
        p.points = {{h.lo, 0.0}};
        return p;
    }
    const double w = h.binWidth();
    const double c0 = double(h.counts.front());
    const double N = double(h.total);
    if (N - c0 <= 0) {  // everything in the first bin: a constant volume
        p.points = {{h.lo, top}};
        return p;
    }
    p.points.push_back({h.lo, 0.0});
    double c = c0;
    for (size_t i = 1; i < h.counts.size(); ++i) {
        // Level reached at the upper edge of bin i (its voxels are spread over the bin).
        const double prev = (c - c0) / (N - c0) * top;
        c += double(h.counts[i]);
        const double lvl = (c - c0) / (N - c0) * top;
        const double xLo = h.lo + w * double(i), xHi = h.lo + w * double(i + 1);
        if (lvl == prev) continue;  // empty bin: flat, keep only the run's ends
        if (p.points.back().x < xLo) p.points.push_back({xLo, prev});
        p.points.push_back({i + 1 == h.counts.size() ? h.hi : xHi, lvl});
    }
    return p;
}

TransferFunction jndHistogramEqualize(const DerivedFields& fields, Operand operand, const DisplayProfile& profile,
                                      int bins) {
    TransferFunction tf;
    tf.operand = operand;
    tf.level = equalizeHistogram(fields.histogram(operand, bins), profile.jndSteps());
    return tf;
}

Histogram projectedHistogram(const RenderResult& r, int bins) {
    if (bins < 1) throw Error("projected histogram: " + std::to_string(bins) + " bins; expected at least 1");
    Histogram h;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t i = 0; i < r.hit.size(); ++i)
        if (r.hit[i]) {
            lo = std::min(lo, double(r.projected.data[i]));
            hi = std::max(hi, double(r.projected.data[i]));
        }
    if (lo > hi) lo = hi = 0;
    h.lo = lo;
    h.hi = hi > lo ? hi : lo + 1.0;
    h.counts.assign(bins, 0);
    const double scale = bins / (h.hi - h.lo);
    for (size_t i = 0; i < r.hit.size(); ++i)
        if (r.hit[i]) {
            ++h.counts[std::clamp(static_cast<int>((r.projected.data[i] - h.lo) * scale), 0, bins - 1)];
            ++h.total;
        }
    return h;
}

TransferFunction jndHistogramEqualizeProjected(const RenderResult& r, Operand operand, const DisplayProfile& profile,
                                               int bins) {
    if (r.hit.empty())
        throw InputError("image-space histogram equalization: the render has no projected maxima; expected a max render");
    TransferFunction tf;
    tf.operand = operand;
    tf.level = equalizeHistogram(projectedHistogram(r, bins), profile.jndSteps());
    return tf;
}

ContextGradientRange contextGradientRange(const Histogram& h) {
    ContextGradientRange out;
    const double w = h.binWidth();
    if (h.total == 0) {
        out.lo = h.lo;
        out.hi = h.hi;
        return out;
    }
    // Otsu (1979): the threshold that maximises the between-class variance.
    const double N = double(h.total);
    double sumAll = 0;
    for (size_t i = 0; i < h.counts.size(); ++i) sumAll += double(i) * double(h.counts[i]);
    double wB = 0, sumB = 0, best = -1;
    size_t bestI = 0;
    for (size_t i = 0; i + 1 < h.counts.size(); ++i) {
        wB += double(h.counts[i]);
        sumB += double(i) * double(h.counts[i]);
        const double wF = N - wB;
        if (wB <= 0 || wF <= 0) continue;
        const double mB = sumB / wB, mF = (sumAll - sumB) / wF;
        const double between = wB * wF * (mB - mF) * (mB - mF);
        if (between > best) {
            best = between;
            bestI = i;
        }
    }
    out.lo = h.lo + w * double(bestI + 1);
    double above = 0, c = 0;
    out.hi = h.hi;
    bool hiSet = false;
    for (size_t i = 0; i < h.counts.size(); ++i) {
        c += double(h.counts[i]);
        if (i > bestI) above += double(h.counts[i]);
        if (!hiSet && c >= 0.995 * N) {
            out.hi = h.lo + w * double(i + 1);
            hiSet = true;
        }
    }
    if (!(out.hi > out.lo)) out.hi = out.lo + w;
    out.boundary_fraction = above / N;
    return out;
}

TransferFunction focusContextRemap(const TransferFunction& user, const DerivedFields& fields,
                                   const DisplayProfile& profile, const FocusContextOptions& o) {
    if (user.operand != Operand::Value)
        throw InputError(std::string("focus+context: the user transfer function is over '") + toString(user.operand) +
                         "'; expected one over the value");
    user.level.validate("focus+context user transfer function");
    const bool anyNonzero = std::any_of(user.level.points.begin(), user.level.points.end(),
                                        [](const ControlPoint& p) { return p.y > 0; });
    if (!anyNonzero)
        throw InputError("focus+context: the user transfer function is zero everywhere; expected a non-zero focus");
    const double steps = profile.jndSteps();
    const Histogram gh = fields.histogram(Operand::Gradient, 256);
    const ContextGradientRange auto_ = contextGradientRange(gh);
    double budget = o.budget_jnd;
    if (o.budget_from_histogram) budget = std::round(steps * std::clamp(auto_.boundary_fraction, 0.1, 0.5));
    if (!(budget >= 0 && budget < steps))
        throw InputError("focus+context: context budget " + std::to_string(budget) + " JND; expected 0 … " +
                         std::to_string(steps) + " JND (the display's jnd_steps), exclusive");
    const double glo = o.gradient_lo.value_or(auto_.lo);
    const double ghi = std::max(o.gradient_hi.value_or(auto_.hi), glo + 1e-9);

    TransferFunction tf;
    tf.operand = Operand::Value;
    tf.a_star = user.a_star;
    tf.b_star = user.b_star;
    // Focus: non-zero levels 0 … steps → budget … steps; zero stays zero (steps at the edges).
    const auto& pts = user.level.points;
    const double k = (steps - budget) / steps;
    for (size_t i = 0; i < pts.size(); ++i) {
        const double y = std::clamp(pts[i].y, 0.0, steps);
        if (y > 0) {
            tf.level.points.push_back({pts[i].x, budget + k * y});
            continue;
        }
        const bool prevNonzero = i > 0 && pts[i - 1].y > 0;
        const bool nextNonzero = i + 1 < pts.size() && pts[i + 1].y > 0;
        if (prevNonzero) tf.level.points.push_back({pts[i].x, budget});
        tf.level.points.push_back({pts[i].x, 0.0});
        if (nextNonzero) tf.level.points.push_back({pts[i].x, budget});
    }
    ContextTf ctx;
    ctx.budget = budget;
    if (o.equalize_context) {
        // Equalize the gradient histogram restricted to [glo, ghi].
        Histogram sub;
        sub.lo = glo;
        sub.hi = ghi;
        sub.counts.assign(128, 0);
        const Field& g = fields.field(Operand::Gradient);
        const auto& mask = fields.paddingMask();
        for (size_t i = 0; i < g.data.size(); ++i) {
            if (!mask.empty() && mask[i]) continue;
            const double v = g.data[i];
            if (v < glo || v > ghi) continue;
            ++sub.counts[std::clamp(static_cast<int>((v - glo) / (ghi - glo) * 128), 0, 127)];
            ++sub.total;
        }
        ctx.gradient_level = equalizeHistogram(sub, budget);
        if (ctx.gradient_level.points.size() < 2) ctx.gradient_level.points = {{glo, 0.0}, {ghi, budget}};
    } else {
        ctx.gradient_level.points = {{glo, 0.0}, {ghi, budget}};
    }
    tf.context = ctx;
    return tf;
}

}  // namespace hdrvr
