#include "app/viewer/preset_io.h"

#include "core/error.h"
#include "core/output_set.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace hdrvr::viewer {

namespace {
nlohmann::json points(const PiecewiseLinear& f) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : f.points) a.push_back({p.x, p.y});
    return a;
}
PiecewiseLinear scaled(PiecewiseLinear f, double s) {
    for (auto& p : f.points) p.y *= s;
    return f;
}
}  // namespace

std::string presetToJson(const Preset& p) {
    nlohmann::json j;
    j["name"] = p.name;
    j["description"] = p.description;
    j["operator"] = toString(p.op);
    j["unit"] = p.fraction ? "fraction" : "jnd";
    j["level"] = points(p.tf.level);
    if (p.tf.a_star) j["a_star"] = points(*p.tf.a_star);
    if (p.tf.b_star) j["b_star"] = points(*p.tf.b_star);
    if (p.reference_mm > 0) j["reference_mm"] = p.reference_mm;
    if (p.context_budget_fraction) j["focus_context"] = {{"budget_fraction", *p.context_budget_fraction}};
    if (p.shading_limit_fraction) j["shading"] = {{"limit_fraction", *p.shading_limit_fraction}};
    if (p.slab_mm) j["slab"] = {{"thickness_mm", *p.slab_mm}};
    return j.dump(2) + "\n";
}

Preset makePreset(const std::string& name, Operator op, const TransferFunction& tf, const DisplayProfile& profile,
                  std::optional<double> budget, double referenceMm) {
    Preset p;
    p.name = name;
    p.description = "saved by hdrvr-viewer on display '" + profile.name() + "' (" +
                    std::to_string(profile.jndSteps()) + " JND)";
    p.op = op;
    p.fraction = true;
    const double s = 1.0 / std::max(1, profile.jndSteps());
    p.tf = tf;
    p.tf.context.reset();
    p.tf.level = scaled(tf.level, s);
    p.reference_mm = referenceMm;
    if (budget) p.context_budget_fraction = *budget * s;
    return p;
}

void savePreset(const Preset& preset, const std::filesystem::path& file) {
    writeFileAtomically(file, presetToJson(preset));
}

}  // namespace hdrvr::viewer
