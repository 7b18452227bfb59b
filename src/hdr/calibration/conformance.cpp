#include "hdr/calibration/conformance.h"

#include "core/error.h"
#include "core/format_number.h"
#include "hdr/perception/gsdf.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hdrvr {
namespace {
// TG18 luminance response: contrast per JND between two luminances J apart.
double contrastPerJnd(double La, double Lb, double dj) { return 2.0 * (Lb - La) / ((Lb + La) * dj); }
}  // namespace

const char* toString(DisplayClass c) { return c == DisplayClass::Primary ? "primary" : "secondary"; }

DisplayClass displayClassFromString(const std::string& s) {
    if (s == "primary") return DisplayClass::Primary;
    if (s == "secondary") return DisplayClass::Secondary;
    throw InputError("display class '" + s + "' is unknown; expected one of: primary, secondary");
}

double contrastTolerance(DisplayClass c) { return c == DisplayClass::Primary ? 0.10 : 0.20; }
double requiredLuminanceRatio(DisplayClass c) { return c == DisplayClass::Primary ? 250.0 : 100.0; }

ConformanceReport assessConformance(const std::vector<CurvePoint>& levels, double maxLevel, Luminance ambient,
                                    DisplayClass cls) {
    if (levels.size() < 2)
        throw InputError("conformance: " + std::to_string(levels.size()) + " measured levels; expected at least 2");
    if (levels.front().ddl != 0 || levels.back().ddl != maxLevel)
        throw InputError("conformance: measured levels span " + formatNumber(levels.front().ddl) + ".." +
                         formatNumber(levels.back().ddl) + "; expected 0.." + formatNumber(maxLevel));
    for (size_t i = 1; i < levels.size(); ++i)
        if (!(levels[i].ddl > levels[i - 1].ddl))
            throw InputError("conformance: level " + formatNumber(levels[i].ddl) + " does not increase after " +
                             formatNumber(levels[i - 1].ddl));
    if (!(std::isfinite(ambient.cd_m2) && ambient.cd_m2 >= 0))
        throw InputError("conformance: ambient " + formatNumber(ambient.cd_m2) + " cd/m² is not a finite value >= 0");

    ConformanceReport r;
    r.displayClass = cls;
    r.tolerancePercent = 100.0 * contrastTolerance(cls);
    r.black = {levels.front().cd_m2};
    r.peak = {levels.back().cd_m2};
    r.ambient = ambient;
    r.minAtEye = {r.black.cd_m2 + ambient.cd_m2};
    r.maxAtEye = {r.peak.cd_m2 + ambient.cd_m2};
    r.luminanceRatio = r.minAtEye.cd_m2 > 0 ? r.maxAtEye.cd_m2 / r.minAtEye.cd_m2 : INFINITY;
    r.requiredRatio = requiredLuminanceRatio(cls);
    r.luminanceRatioPass = r.luminanceRatio >= r.requiredRatio;
    r.ambientToBlack = r.black.cd_m2 > 0 ? ambient.cd_m2 / r.black.cd_m2 : (ambient.cd_m2 > 0 ? INFINITY : 0.0);
    r.ambientPass = r.ambientToBlack <= kAmbientToBlackLimit;
    r.ambientTg18Ok = r.ambientToBlack < kAmbientToBlackTg18;
    r.jndMin = gsdfIndex(r.minAtEye).value;
    r.jndMax = gsdfIndex(r.maxAtEye).value;
    r.jndSteps = int(std::floor(r.jndMax - r.jndMin));

    const double tol = contrastTolerance(cls);
    const auto jOf = [&](double level) { return r.jndMin + (level / maxLevel) * (r.jndMax - r.jndMin); };
    for (size_t i = 0; i + 1 < levels.size(); ++i) {
        ContrastStep s;
        s.levelLow = levels[i].ddl;
        s.levelHigh = levels[i + 1].ddl;
        s.jndLow = jOf(s.levelLow);
        s.jndHigh = jOf(s.levelHigh);
        s.low = {levels[i].cd_m2 + ambient.cd_m2};
        s.high = {levels[i + 1].cd_m2 + ambient.cd_m2};
        const double dj = s.jndHigh - s.jndLow;
        s.measured = contrastPerJnd(s.low.cd_m2, s.high.cd_m2, dj);
        s.expected = contrastPerJnd(gsdfLuminance({s.jndLow}).cd_m2, gsdfLuminance({s.jndHigh}).cd_m2, dj);
        s.deviationPercent = 100.0 * (s.measured - s.expected) / s.expected;
        s.pass = std::abs(s.deviationPercent) <= 100.0 * tol;
        r.maxDeviationPercent = std::max(r.maxDeviationPercent, std::abs(s.deviationPercent));
        r.failingSteps += s.pass ? 0 : 1;
        r.steps.push_back(s);
    }
    r.contrastPass = r.failingSteps == 0;
    r.pass = r.contrastPass && r.luminanceRatioPass && r.ambientPass;
    return r;
}

}  // namespace hdrvr
