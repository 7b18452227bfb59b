#include "hdr/display/display_profile.h"

#include "hdr/display/characteristic_curve.h"
#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "hdr/perception/gsdf.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hdrvr {
namespace {

std::string fmt(double v) { return profileNumber(v); }

[[noreturn]] void refuse(const DisplayProfileSpec& s, const std::string& what) { refuseProfile(s, what); }

void checkChromaticity(const DisplayProfileSpec& s, const char* field, Chromaticity c) {
    if (!(c.x > 0 && c.y > 0 && c.x + c.y <= 1.0))
        refuse(s, std::string("primaries.") + field + " (" + fmt(c.x) + ", " + fmt(c.y) +
                      ") is not a CIE xy chromaticity (x > 0, y > 0, x + y <= 1)");
}

}  // namespace

std::string profileNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

void refuseProfile(const DisplayProfileSpec& s, const std::string& what) {
    throw InputError("display profile '" + s.name + "': " + what);
}

const char* toString(BacklightEncoding e) {
    switch (e) {
        case BacklightEncoding::Grey8: return "grey8";
        case BacklightEncoding::Grey10: return "grey10";
        case BacklightEncoding::Rg16: return "rg16";
    }
    return "?";
}

int capacityBits(BacklightEncoding e) {
    return e == BacklightEncoding::Grey8 ? 8 : e == BacklightEncoding::Grey10 ? 10 : 16;
}

BacklightEncoding defaultBacklightEncoding(int driveBits) {
    return driveBits <= 8 ? BacklightEncoding::Grey8 : driveBits <= 10 ? BacklightEncoding::Grey10 : BacklightEncoding::Rg16;
}

DisplayProfile::DisplayProfile(DisplayProfileSpec spec) : spec_(std::move(spec)) {
    const auto& s = spec_;
    if (s.name.empty()) throw InputError("display profile: name is empty; expected a non-empty name");
    const auto requireLuminance = [&](const char* field, double v, bool zeroAllowed) {
        if (!(std::isfinite(v) && ((zeroAllowed && v == 0) || (v >= kMinProfileLuminanceCdM2 && v <= kMaxProfileLuminanceCdM2))))
            refuse(s, std::string(field) + " " + fmt(v) + " cd/m² is not " + (zeroAllowed ? "0 or " : "") + "within " +
                          fmt(kMinProfileLuminanceCdM2) + " … " + fmt(kMaxProfileLuminanceCdM2) + " cd/m²");
    };
    requireLuminance("peak_cd_m2", s.peak_cd_m2, false);
    requireLuminance("black_cd_m2", s.black_cd_m2, false);
    if (!(s.black_cd_m2 < s.peak_cd_m2))
        refuse(s, "black " + fmt(s.black_cd_m2) + " cd/m² is not below peak " + fmt(s.peak_cd_m2) + " cd/m²");
    requireLuminance("ambient_cd_m2", s.ambient_cd_m2, true);
    checkChromaticity(s, "red", s.primaries.red);
    checkChromaticity(s, "green", s.primaries.green);
    checkChromaticity(s, "blue", s.primaries.blue);
    checkChromaticity(s, "white", s.primaries.white);

    const auto& p = s.panel;
    if (p.bits < 1 || p.bits > 16) refuse(s, "panel.bits " + std::to_string(p.bits) + " is not in 1..16");
    if (p.model == PanelResponse::Model::Gamma && !(std::isfinite(p.gamma) && p.gamma > 0.1 && p.gamma < 10))
        refuse(s, "panel.gamma " + fmt(p.gamma) + " is not in 0.1..10");
    if (p.model == PanelResponse::Model::Table) {
        if (p.table.size() < 2)
            refuse(s, "panel.table has " + std::to_string(p.table.size()) + " points; expected at least 2");
        for (size_t i = 0; i < p.table.size(); ++i) {
            const auto [ddl, L] = p.table[i];
            if (!std::isfinite(ddl) || !std::isfinite(L) || L < 0)
                refuse(s, "panel.table[" + std::to_string(i) + "] (" + fmt(ddl) + ", " + fmt(L) +
                              ") is not a finite (ddl, cd/m² >= 0) pair");
            if (i > 0 && !(ddl > p.table[i - 1].first && L > p.table[i - 1].second))
                refuse(s, "panel.table[" + std::to_string(i) + "] (" + fmt(ddl) + ", " + fmt(L) +
                              ") does not increase in both ddl and luminance");
            tableDdl_.push_back(ddl);
            tableCdM2_.push_back(L);
        }
        tableSlope_ = monotoneCubicSlopes(tableDdl_, tableCdM2_);
    }
    if (s.calibration) {
        const auto& c = *s.calibration;
        if (c.function != "gsdf" && c.function != "pq")
            refuse(s, "calibration.function '" + c.function + "' is not one of: gsdf, pq");
        if (c.input_bits < 1 || c.input_bits > 16)
            refuse(s, "calibration.input_bits " + std::to_string(c.input_bits) + " is not in 1..16");
        const size_t n = size_t(1) << c.input_bits;
        if (c.lut.size() != n)
            refuse(s, "calibration.lut has " + std::to_string(c.lut.size()) + " entries; expected 2^" +
                          std::to_string(c.input_bits) + " = " + std::to_string(n));
        const int maxOut = (1 << p.bits) - 1;
        for (size_t i = 0; i < n; ++i) {
            if (c.lut[i] < 0 || c.lut[i] > maxOut)
                refuse(s, "calibration.lut[" + std::to_string(i) + "] " + std::to_string(c.lut[i]) +
                              " is not a drive level in 0.." + std::to_string(maxOut));
            if (i > 0 && c.lut[i] < c.lut[i - 1])
                refuse(s, "calibration.lut[" + std::to_string(i) + "] " + std::to_string(c.lut[i]) +
                              " is below the previous entry " + std::to_string(c.lut[i - 1]) + "; expected non-decreasing");
        }
        if (!c.display_class.empty() && c.display_class != "primary" && c.display_class != "secondary")
            refuse(s, "calibration.class '" + c.display_class + "' is not one of: primary, secondary");
    }
    displayProcessor(s.kind).validate(s);

    jndMin_ = gsdfIndex(minLuminance());
    jndMax_ = gsdfIndex(maxLuminance());
    jndSteps_ = static_cast<int>(std::floor(jndMax_.value - jndMin_.value));
}

Luminance DisplayProfile::luminanceAtLevel(double level) const {
    const double j = std::clamp(jndMin_.value + level, jndMin_.value, jndMax_.value);
    return gsdfLuminance({j});
}

double DisplayProfile::levelOf(Luminance L) const { return gsdfIndex(L).value - jndMin_.value; }

double DisplayProfile::panelOutput(double ddl) const {
    const auto& p = spec_.panel;
    const double maxDdl = panelMaxDdl();
    const double v = std::clamp(ddl / maxDdl, 0.0, 1.0);
    switch (p.model) {
        case PanelResponse::Model::Gamma: return std::pow(v, p.gamma);
        case PanelResponse::Model::Gsdf: {
            // A GSDF-calibrated panel: equal DDL steps are equal JND steps between L'min and L'max.
            const double L = gsdfLuminance({jndMin_.value + v * (jndMax_.value - jndMin_.value)}).cd_m2;
            return std::clamp((L - minLuminance().cd_m2) / (spec_.peak_cd_m2 - spec_.black_cd_m2), 0.0, 1.0);
        }
        case PanelResponse::Model::Table: {
            const auto& x = tableDdl_;
            const double d = std::clamp(ddl, x.front(), x.back());
            auto it = std::upper_bound(x.begin(), x.end(), d);
            if (it == x.end()) return 1.0;
            const size_t k = size_t(std::distance(x.begin(), it)) - 1;
            const double L = monotoneCubicEval(x, tableCdM2_, tableSlope_, k, d);
            return (L - tableCdM2_.front()) / (tableCdM2_.back() - tableCdM2_.front());
        }
    }
    return v;
}

double DisplayProfile::panelDrive(double out) const {
    const auto& p = spec_.panel;
    const double maxDdl = panelMaxDdl();
    out = std::clamp(out, 0.0, 1.0);
    if (p.model == PanelResponse::Model::Gamma) return maxDdl * std::pow(out, 1.0 / p.gamma);
    // Monotone response: invert by bisection (used per table entry, never per pixel).
    double lo = 0, hi = maxDdl;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (panelOutput(mid) < out ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

}  // namespace hdrvr
