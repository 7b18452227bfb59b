#include "render/auto_tf.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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

CurveDifference curveDifference(const PiecewiseLinear& a, const PiecewiseLinear& b, double lo, double hi) {
    CurveDifference out;
    std::vector<double> xs{lo, hi};
    for (const auto* c : {&a, &b})
        for (const ControlPoint& p : c->points)
            if (p.x > lo && p.x < hi) xs.push_back(p.x);
    std::sort(xs.begin(), xs.end());
    // Between consecutive breakpoints of either curve the difference d is linear. At a step (equal x)
    // the curves evaluate to their right-hand value, so the left-hand one is read just below it.
    double integral = 0;
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
        const double x0 = xs[i], x1 = xs[i + 1];
        if (!(x1 > x0)) continue;
        const double eps = 1e-9 * std::max(1.0, std::abs(x1 - x0));
        const double d0 = a(x0) - b(x0);
        const double d1 = a(std::max(x0, x1 - eps)) - b(std::max(x0, x1 - eps));
        out.max = std::max({out.max, std::abs(d0), std::abs(d1)});
        // ∫|d| of a linear d over [x0, x1]: split at its zero when it changes sign.
        if ((d0 >= 0) == (d1 >= 0)) {
            integral += 0.5 * (std::abs(d0) + std::abs(d1)) * (x1 - x0);
        } else {
            const double t = d0 / (d0 - d1);
            integral += 0.5 * (std::abs(d0) * t + std::abs(d1) * (1 - t)) * (x1 - x0);
        }
    }
    for (const auto* c : {&a, &b})
        for (const ControlPoint& p : c->points)
            if (p.x >= lo && p.x <= hi) out.max = std::max(out.max, std::abs(a(p.x) - b(p.x)));
    out.mean = hi > lo ? integral / (hi - lo) : out.max;
    return out;
}

SimplifiedCurve simplifyCurve(const PiecewiseLinear& exact, int maxPoints) {
    if (maxPoints < 2) throw Error("simplifyCurve: " + std::to_string(maxPoints) + " points; expected at least 2");
    const auto& p = exact.points;
    const size_t n = p.size();
    SimplifiedCurve out;
    if (n <= static_cast<size_t>(maxPoints)) {
        out.curve = exact;
        return out;
    }
    // chord[i][j]: the largest distance in y of the points strictly between i and j from the chord
    // i → j (infinite across a step, which a chord cannot follow).
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> chord(n * n, inf);
    for (size_t i = 0; i < n; ++i) {
        chord[i * n + i] = 0;
        for (size_t j = i + 1; j < n; ++j) {
            const double dx = p[j].x - p[i].x;
            if (!(dx > 0)) {
                chord[i * n + j] = j == i + 1 ? 0 : inf;
                continue;
            }
            double e = 0;
            for (size_t m = i + 1; m < j && e < inf; ++m) {
                if (!(p[m].x > p[i].x) || !(p[m].x < p[j].x)) {
                    e = inf;
                    break;
                }
                const double y = p[i].y + (p[j].y - p[i].y) * (p[m].x - p[i].x) / dx;
                e = std::max(e, std::abs(p[m].y - y));
            }
            chord[i * n + j] = e;
        }
    }
    // best[k][j]: the smallest max error of a polyline from point 0 to point j with k + 1 points.
    const size_t K = static_cast<size_t>(maxPoints);
    std::vector<double> best(K * n, inf);
    std::vector<size_t> from(K * n, 0);
    best[0] = 0;
    for (size_t k = 1; k < K; ++k)
        for (size_t j = 1; j < n; ++j)
            for (size_t i = k - 1; i < j; ++i) {
                const double prev = best[(k - 1) * n + i];
                if (prev == inf) continue;
                const double e = std::max(prev, chord[i * n + j]);
                if (e < best[k * n + j]) {
                    best[k * n + j] = e;
                    from[k * n + j] = i;
                }
            }
    size_t k = 1;
    for (size_t c = 1; c < K; ++c)
        if (best[c * n + n - 1] < best[k * n + n - 1]) k = c;  // the fewest points reaching the least error
    if (best[k * n + n - 1] == inf)
        throw InputError("simplifyCurve: the curve has more steps than " + std::to_string(maxPoints) +
                         " points can follow; expected a continuous curve");
    std::vector<size_t> keep{n - 1};
    for (size_t j = n - 1, c = k; c > 0; --c) {
        j = from[c * n + j];
        keep.push_back(j);
    }
    std::reverse(keep.begin(), keep.end());
    for (size_t i : keep) out.curve.points.push_back(p[i]);
    const CurveDifference d = curveDifference(out.curve, exact, p.front().x, p.back().x);
    out.max_jnd = d.max;
    out.mean_jnd = d.mean;
    return out;
}

namespace {
// The bins of `h` from `first` on, as a histogram of their own.
Histogram tail(const Histogram& h, size_t first) {
    Histogram t;
    const double w = h.binWidth();
    t.lo = h.lo + w * double(first);
    t.hi = h.hi;
    t.counts.assign(h.counts.begin() + static_cast<std::ptrdiff_t>(std::min(first, h.counts.size())), h.counts.end());
    for (auto c : t.counts) t.total += c;
    return t;
}
size_t binOf(const Histogram& h, double x) {
    const double w = h.binWidth();
    return w > 0 ? static_cast<size_t>(std::clamp(std::lround((x - h.lo) / w), 0L, long(h.counts.size()))) : 0;
}

// dvrAutoTf's two Otsu classes of the value histogram: the object above t1 and the dense part of it
// above t2.
struct OtsuClasses {
    Histogram object, dense;
    bool twoClasses() const { return dense.total > 0 && dense.lo > object.lo; }
};
OtsuClasses otsuClasses(const Histogram& h) {
    OtsuClasses c;
    c.object = tail(h, binOf(h, contextGradientRange(h).lo));
    c.dense = tail(c.object, binOf(c.object, contextGradientRange(c.object).lo));
    return c;
}
}  // namespace

std::optional<ValueRange> otsuFocusRange(const DerivedFields& fields) {
    const OtsuClasses c = otsuClasses(fields.histogram(Operand::Value, 256));
    if (!c.twoClasses() || !(c.dense.hi > c.dense.lo)) return std::nullopt;
    return ValueRange{c.dense.lo, c.dense.hi};
}

DvrAutoTf dvrAutoTf(const DerivedFields& fields, const DisplayProfile& profile, double veil_fraction) {
    const double top = profile.jndSteps();
    const Histogram h = fields.histogram(Operand::Value, 256);
    DvrAutoTf out;
    out.tf.operand = Operand::Value;
    const OtsuClasses classes = otsuClasses(h);
    const Histogram& dense = classes.dense;
    out.t1 = classes.object.lo;
    out.t2 = dense.lo;
    if (!classes.twoClasses()) {  // too few values for two classes: a plain ramp
        out.tf = linearRamp(Operand::Value, h.lo, h.hi, top);
        return out;
    }
    const double veil = veil_fraction * top;
    PiecewiseLinear level;
    level.points = {{out.t1, 0.0}, {out.t1 + 0.25 * (out.t2 - out.t1), veil}};
    const PiecewiseLinear eq = equalizeHistogram(dense, top - veil);
    for (const ControlPoint& c : eq.points)
        if (c.x >= out.t2) level.points.push_back({c.x, veil + c.y});
    if (level.points.back().x < h.hi) level.points.push_back({h.hi, top});
    out.tf.level = level;
    return out;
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
    if (o.focus_range && !(std::isfinite(o.focus_range->lo) && std::isfinite(o.focus_range->hi) &&
                           o.focus_range->lo < o.focus_range->hi))
        throw InputError("focus+context: focus range " + std::to_string(o.focus_range->lo) + " … " +
                         std::to_string(o.focus_range->hi) + "; expected finite values with lo < hi");
    const bool anyNonzero = std::any_of(user.level.points.begin(), user.level.points.end(),
                                        [](const ControlPoint& p) { return p.y > 0; });
    if (!anyNonzero && !o.focus_range)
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
    const auto& pts = user.level.points;
    const double k = (steps - budget) / steps;
    if (o.focus_range) {
        // Focus by value: [lo, hi] at budget + k · user(x), 0 (context) outside, steps at the ends.
        const double lo = o.focus_range->lo, hi = o.focus_range->hi;
        auto focusLevel = [&](double x) { return budget + k * std::clamp(user.level(x), 0.0, steps); };
        tf.level.points.push_back({lo, 0.0});
        tf.level.points.push_back({lo, focusLevel(lo)});
        for (const ControlPoint& q : pts)
            if (q.x > lo && q.x < hi) tf.level.points.push_back({q.x, focusLevel(q.x)});
        tf.level.points.push_back({hi, focusLevel(hi)});
        tf.level.points.push_back({hi, 0.0});
    }
    // Focus: non-zero levels 0 … steps → budget … steps; zero stays zero (steps at the edges).
    for (size_t i = 0; i < pts.size() && !o.focus_range; ++i) {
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
