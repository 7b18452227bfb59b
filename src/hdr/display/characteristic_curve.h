#pragma once
// The characteristic curve of a display (PS3.14 §7 "characteristic curve"): emitted luminance as a
// function of the digital driving level, interpolated from photometer readings.
//
// Interpolation is the monotone piecewise-cubic Hermite of Fritsch & Carlson (SIAM J. Numer. Anal.
// 17(2), 1980): C1, through every reading, and monotone wherever the readings are — a cubic spline
// (DCMTK's default) can overshoot between sparse readings and make the inverse ambiguous. It works on
// luminance in cd/m², as DCMTK does, so hdrvr and dcmdspfn interpolate the same quantity.
#include "hdr/display/measurements.h"
#include "core/units.h"

#include <string>
#include <vector>

namespace hdrvr {

struct CurvePoint {
    double ddl = 0.0;
    double cd_m2 = 0.0;  // emitted, ambient excluded
};

class CharacteristicCurve {
public:
    // What "too sparse" means: fewer readings than this …
    static constexpr int kMinReadings = 5;
    // … or a gap between neighbouring readings wider than this fraction of the DDL range (TG18-LN
    // measures 18 levels, 1/17 of the range apart; a quarter leaves the interpolation guessing).
    static constexpr double kMaxGapFraction = 0.25;

    // Throws InputError naming `origin` and listing the offending points when the readings are not
    // strictly increasing in DDL and luminance, are negative or not finite, do not start at DDL 0 and end
    // at maxDdl (black and peak must be measured, PS3.14 §6), or are too sparse (above).
    CharacteristicCurve(std::vector<CurvePoint> points, int maxDdl, const std::string& origin);
    explicit CharacteristicCurve(const MeasurementSet& m);

    // Emitted luminance at a (fractional) DDL; clamped to [0, maxDdl]. Never throws.
    Luminance at(double ddl) const;
    // Fractional DDL whose emitted luminance is L; clamped to [black, peak]. Never throws.
    double ddlFor(Luminance emitted) const;
    // The integer DDL whose luminance is nearest to L (PS3.14 §7: the DDL closest to the target).
    int nearestDdl(Luminance emitted) const;

    int maxDdl() const { return maxDdl_; }
    Luminance black() const { return {points_.front().cd_m2}; }
    Luminance peak() const { return {points_.back().cd_m2}; }
    const std::vector<CurvePoint>& points() const { return points_; }

private:
    double hermite(size_t seg, double ddl) const;
    std::vector<CurvePoint> points_;
    std::vector<double> x_, y_;  // the points as DDL and cd/m² columns
    std::vector<double> slope_;  // dL/dDDL at each point (Fritsch–Carlson)
    int maxDdl_ = 0;
};

// Fritsch–Carlson slopes for strictly increasing x and non-decreasing y (shared with the profile's
// Table panel model so both interpolate the same way).
std::vector<double> monotoneCubicSlopes(const std::vector<double>& x, const std::vector<double>& y);
// Evaluate the Hermite cubic of segment [x[k], x[k+1]] at v (x[k] <= v <= x[k+1]).
double monotoneCubicEval(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& m,
                         size_t k, double v);

}  // namespace hdrvr
