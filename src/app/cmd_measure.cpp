// hdrvr measure INPUT [--series …] [--roi X,Y,Z:RADIUS_MM[:PLANE]] [--distance X1,Y1,Z1:X2,Y2,Z2]
// [--at X,Y,Z] [--json]: a circular ROI's statistics, a distance and the value at a point, all in
// patient millimetres (LPS), computed by the library code the viewer's slice views use
// (render/slice_measure.h).
#include "app/cli.h"
#include "app/progress_line.h"
#include "app/render_input.h"
#include "core/error.h"
#include "core/format_number.h"
#include "app/sources/volume_source.h"
#include "render/mpr.h"
#include "render/slice_measure.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

namespace hdrvr::cli {

namespace {

struct MeasureOpts {
    std::string input, raw, series, roi, distance, at;
    bool json = false;
};

const char* kRoiForm = "X,Y,Z:RADIUS_MM[:PLANE] (centre in mm, LPS; radius in mm, more than 0; PLANE axial, coronal "
                       "or sagittal, default axial)";

EllipseRoi parseRoi(const std::string& text) {
    const auto bad = [&](const std::string& why) {
        return InputError("--roi '" + text + "': " + why + "; expected " + kRoiForm);
    };
    const size_t c1 = text.find(':');
    if (c1 == std::string::npos) throw bad("no radius");
    const size_t c2 = text.find(':', c1 + 1);
    EllipseRoi roi;
    roi.centre = parsePatientPoint(text.substr(0, c1), "--roi centre");
    const std::string r = text.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1);
    double radius = 0;
    char tail = 0;
    if (std::sscanf(r.c_str(), "%lf%c", &radius, &tail) != 1 || !std::isfinite(radius))
        throw bad("radius '" + r + "' is not a number");
    if (!(radius > 0)) throw bad("radius " + formatNumber(radius) + " mm is not positive");
    roi.semi_right_mm = roi.semi_down_mm = radius;
    if (c2 != std::string::npos) {
        const std::string plane = text.substr(c2 + 1);
        if (plane == "axial") roi.plane = SlicePlane::Axial;
        else if (plane == "coronal") roi.plane = SlicePlane::Coronal;
        else if (plane == "sagittal") roi.plane = SlicePlane::Sagittal;
        else throw bad("plane '" + plane + "' is not axial, coronal or sagittal");
    }
    return roi;
}

std::pair<Vec3, Vec3> parseDistance(const std::string& text) {
    const size_t c = text.find(':');
    if (c == std::string::npos || text.find(':', c + 1) != std::string::npos)
        throw InputError("--distance '" + text + "' is not X1,Y1,Z1:X2,Y2,Z2 (two points, mm in LPS patient coordinates)");
    return {parsePatientPoint(text.substr(0, c), "--distance start"), parsePatientPoint(text.substr(c + 1), "--distance end")};
}

double rounded(double x) { return std::round(x * 1e4) / 1e4 + 0.0; }

}  // namespace

void addMeasureCommand(CLI::App& app, Registry& r) {
    auto o = std::make_shared<MeasureOpts>();
    auto* sub = app.add_subcommand(
        "measure",
        "Measure in patient space (mm, LPS): a circular ROI's mean, SD, min, max and area on an axial, coronal or "
        "sagittal plane, the distance between two points and the value at a point, as the viewer's slice views "
        "measure them");
    addVolumeInputOptions(sub, o->input, o->raw, o->series);
    sub->add_option("--roi", o->roi, std::string("Circular ROI ") + kRoiForm);
    sub->add_option("--distance", o->distance, "Distance between two points X1,Y1,Z1:X2,Y2,Z2 (mm, LPS)");
    sub->add_option("--at", o->at, "The value (HU for CT, stored units otherwise) at point X,Y,Z (mm, LPS)");
    sub->add_flag("--json", o->json,
                  "Print {\"roi\": {\"plane\", \"mean\", \"sd\", \"min\", \"max\", \"area_mm2\", \"unit\"}, "
                  "\"distance_mm\", \"value\": {\"at_lps_mm\", \"value\", \"unit\"}}: the keys of what was asked");
    r.add(sub, [o]() -> int {
        if (o->roi.empty() && o->distance.empty() && o->at.empty()) {
            throw UsageError("measure: nothing to measure; give --roi X,Y,Z:RADIUS_MM[:PLANE], --distance "
                             "X1,Y1,Z1:X2,Y2,Z2 or --at X,Y,Z");
        }
        // Every value is checked before the (possibly slow) load.
        const std::optional<EllipseRoi> roi = o->roi.empty() ? std::nullopt : std::optional(parseRoi(o->roi));
        const auto ends = o->distance.empty() ? std::nullopt : std::optional(parseDistance(o->distance));
        const auto at = o->at.empty() ? std::nullopt : std::optional(parsePatientPoint(o->at, "--at"));
        const sources::LoadedVolume in = sources::resolveVolume(o->input, o->raw, o->series, app::cliProgress());
        app::clearCliProgress();
        for (const auto& warning : in.warnings) std::cerr << "hdrvr: warning: " << warning << "\n";
        const Volume& v = *in.volume;
        const std::string unit = sliceValueUnit(v);
        // Keys in the documented order (roi: plane, mean, sd, min, max, area_mm2, unit).
        nlohmann::ordered_json report = nlohmann::ordered_json::object();
        std::ostringstream text;
        text << std::fixed;
        if (roi) {
            const RoiStats s = ellipseRoiStats(v, *roi);
            report["roi"] = {{"plane", toString(s.plane)}, {"mean", rounded(s.mean)}, {"sd", rounded(s.sd)},
                             {"min", rounded(s.min)},      {"max", rounded(s.max)},   {"area_mm2", rounded(s.area_mm2)},
                             {"unit", unit}};
            text << "ROI " << toString(s.plane) << " at (" << std::setprecision(1) << roi->centre[0] << ", "
                 << roi->centre[1] << ", " << roi->centre[2] << ") mm, radius " << roi->semi_right_mm << " mm: mean "
                 << s.mean << " " << unit << ", SD " << s.sd << ", min " << s.min << ", max " << s.max << ", area "
                 << s.area_mm2 << " mm² (" << s.samples << " samples at " << std::setprecision(3) << s.pitch_mm << " mm";
            if (s.outside) text << ", " << s.outside << " outside the volume left out";
            text << ")\n";
        }
        if (ends) {
            const double d = distanceMm(ends->first, ends->second);
            report["distance_mm"] = rounded(d);
            text << "distance " << std::setprecision(2) << d << " mm\n";
        }
        if (at) {
            const auto value = sampleVolume(v, *at);
            if (!value)
                throw InputError("--at '" + o->at + "': the point lies outside the volume (or in its padding)");
            report["value"] = {{"at_lps_mm", {rounded((*at)[0]), rounded((*at)[1]), rounded((*at)[2])}},
                               {"value", rounded(*value)}, {"unit", unit}};
            text << "value at (" << std::setprecision(1) << (*at)[0] << ", " << (*at)[1] << ", " << (*at)[2] << ") mm: "
                 << *value << " " << unit << "\n";
        }
        if (o->json) std::cout << report.dump(2) << "\n";
        else std::cout << text.str();
        return kOk;
    });
}

}  // namespace hdrvr::cli
