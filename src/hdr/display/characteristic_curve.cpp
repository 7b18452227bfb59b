#include "hdr/display/characteristic_curve.h"

#include "core/error.h"
#include "core/format_number.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hdrvr {
namespace {


std::string pointText(const CurvePoint& p) { return "(DDL " + formatNumber(p.ddl) + ", " + formatNumber(p.cd_m2) + " cd/m²)"; }

std::vector<CurvePoint> pointsOf(const MeasurementSet& m) {
    std::vector<CurvePoint> out;
    out.reserve(m.readings.size());
    for (const auto& r : m.readings) out.push_back({double(r.ddl), r.emitted.cd_m2});
    return out;
}

}  // namespace

std::vector<double> monotoneCubicSlopes(const std::vector<double>& x, const std::vector<double>& y) {
    const size_t n = x.size();
    std::vector<double> m(n, 0.0);
    if (n < 2) return m;
    std::vector<double> d(n - 1);  // secants
    for (size_t k = 0; k + 1 < n; ++k) d[k] = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for (size_t k = 1; k + 1 < n; ++k) m[k] = (d[k - 1] * d[k] <= 0) ? 0.0 : 0.5 * (d[k - 1] + d[k]);
    // Fritsch–Carlson step 5: limit (alpha, beta) to the circle of radius 3, which keeps each segment
    // monotone.
    for (size_t k = 0; k + 1 < n; ++k) {
        if (d[k] == 0) {
            m[k] = m[k + 1] = 0;
            continue;
        }
        const double a = m[k] / d[k], b = m[k + 1] / d[k];
        const double r = a * a + b * b;
        if (r > 9.0) {
            const double t = 3.0 / std::sqrt(r);
            m[k] = t * a * d[k];
            m[k + 1] = t * b * d[k];
        }
    }
    return m;
}

double monotoneCubicEval(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& m,
                         size_t k, double v) {
    const double h = x[k + 1] - x[k];
    const double t = (v - x[k]) / h, t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * y[k] + (t3 - 2 * t2 + t) * h * m[k] + (-2 * t3 + 3 * t2) * y[k + 1] +
           (t3 - t2) * h * m[k + 1];
}

CharacteristicCurve::CharacteristicCurve(const MeasurementSet& m) : CharacteristicCurve(pointsOf(m), m.maxDdl, m.origin) {}

CharacteristicCurve::CharacteristicCurve(std::vector<CurvePoint> points, int maxDdl, const std::string& origin)
    : points_(std::move(points)), maxDdl_(maxDdl) {
    const std::string who = "characteristic curve " + origin + ": ";
    if (maxDdl_ < 1) throw InputError(who + "maximum DDL " + std::to_string(maxDdl_) + " is not >= 1");
    std::string bad;
    for (size_t i = 0; i < points_.size(); ++i) {
        const auto& p = points_[i];
        if (!std::isfinite(p.ddl) || !std::isfinite(p.cd_m2) || p.cd_m2 < 0 || p.ddl < 0 || p.ddl > maxDdl_)
            bad.append(" ").append(pointText(p)).append(" is not a finite DDL in 0..").append(std::to_string(maxDdl_)).append(" with cd/m² >= 0;");
        else if (i > 0 && !(p.ddl > points_[i - 1].ddl && p.cd_m2 > points_[i - 1].cd_m2))
            bad.append(" ").append(pointText(points_[i - 1])).append(" → ").append(pointText(p)).append(" does not increase;");
    }
    if (!bad.empty())
        throw InputError(who + "not monotone:" + bad.substr(0, bad.size() - 1) +
                         "; expected luminance strictly increasing with DDL");
    // A photometer shows 0 below its range: that is its floor, not the display's black, and a GSDF
    // calibration needs a black above 0 cd/m² (the JND scale is logarithmic).
    if (!points_.empty() && points_.front().cd_m2 == 0)
        throw InputError(who + "the darkest reading, 0 cd/m² at DDL " + formatNumber(points_.front().ddl) +
                         ", is below what the photometer measures; expected the display's black above 0 cd/m² (measure it "
                         "with a more sensitive meter or a longer integration)");
    if (points_.size() < size_t(kMinReadings))
        throw InputError(who + "too sparse: " + std::to_string(points_.size()) + " readings; expected at least " +
                         std::to_string(kMinReadings) + " for a characteristic curve (TG18-LN measures 18)");
    if (points_.front().ddl != 0 || points_.back().ddl != maxDdl_)
        throw InputError(who + "readings span DDL " + formatNumber(points_.front().ddl) + ".." + formatNumber(points_.back().ddl) +
                         "; expected them to include black (DDL 0) and peak (DDL " + std::to_string(maxDdl_) + ")");
    const double maxGap = kMaxGapFraction * maxDdl_;
    for (size_t i = 1; i < points_.size(); ++i)
        if (points_[i].ddl - points_[i - 1].ddl > maxGap)
            bad.append(" ").append(pointText(points_[i - 1])).append(" → ").append(pointText(points_[i])).append(";");
    if (!bad.empty())
        throw InputError(who + "too sparse: gaps wider than " + formatNumber(maxGap) + " DDL (" +
                         formatNumber(100 * kMaxGapFraction) + "% of the range) between" + bad.substr(0, bad.size() - 1));
    for (const auto& p : points_) {
        x_.push_back(p.ddl);
        y_.push_back(p.cd_m2);
    }
    slope_ = monotoneCubicSlopes(x_, y_);
}

double CharacteristicCurve::hermite(size_t k, double ddl) const { return monotoneCubicEval(x_, y_, slope_, k, ddl); }

Luminance CharacteristicCurve::at(double ddl) const {
    if (!(ddl > 0)) return black();
    if (ddl >= maxDdl_) return peak();
    auto it = std::upper_bound(points_.begin(), points_.end(), ddl, [](double v, const CurvePoint& p) { return v < p.ddl; });
    const size_t k = size_t(std::distance(points_.begin(), it)) - 1;
    return {hermite(k, ddl)};
}

double CharacteristicCurve::ddlFor(Luminance L) const {
    if (!(L.cd_m2 > black().cd_m2)) return 0.0;
    if (L.cd_m2 >= peak().cd_m2) return maxDdl_;
    auto it = std::upper_bound(points_.begin(), points_.end(), L.cd_m2,
                               [](double v, const CurvePoint& p) { return v < p.cd_m2; });
    const size_t k = size_t(std::distance(points_.begin(), it)) - 1;
    double lo = points_[k].ddl, hi = points_[k + 1].ddl;
    for (int i = 0; i < 60 && hi - lo > 1e-9; ++i) {  // the segment is monotone: bisection converges
        const double mid = 0.5 * (lo + hi);
        (hermite(k, mid) < L.cd_m2 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

int CharacteristicCurve::nearestDdl(Luminance L) const {
    const double d = ddlFor(L);
    const int lo = std::clamp(int(std::floor(d)), 0, maxDdl_);
    const int hi = std::min(lo + 1, maxDdl_);
    return std::abs(at(lo).cd_m2 - L.cd_m2) <= std::abs(at(hi).cd_m2 - L.cd_m2) ? lo : hi;
}

}  // namespace hdrvr
