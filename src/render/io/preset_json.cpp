#include "render/io/preset_json.h"

#include "core/error.h"
#include "core/text_file.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>
#include <sstream>

namespace hdrvr {

namespace {

using nlohmann::json;

PiecewiseLinear pointsFrom(const json& j, const std::string& what, const std::string& origin) {
    if (!j.is_array()) throw InputError("preset '" + origin + "': '" + what + "' is not an array of [x, y] pairs");
    PiecewiseLinear p;
    for (const auto& e : j) {
        if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
            throw InputError("preset '" + origin + "': '" + what + "' has an entry " + e.dump() + "; expected [x, y] numbers");
        p.points.push_back({e[0].get<double>(), e[1].get<double>()});
    }
    p.validate("preset '" + origin + "' " + what);
    return p;
}

json pointsTo(const PiecewiseLinear& p, double scale = 1.0) {
    json a = json::array();
    for (const auto& c : p.points) a.push_back({c.x, c.y * scale});
    return a;
}

}  // namespace

TransferFunction Preset::forDisplay(const DisplayProfile& profile) const {
    TransferFunction out = tf;
    if (fraction)
        for (auto& c : out.level.points) c.y *= profile.jndSteps();
    return out;
}

double Preset::shadingLimitJnd(const DisplayProfile& profile) const {
    return shading_limit_fraction ? *shading_limit_fraction * profile.jndSteps() : 0.0;
}

namespace {
Preset presetFromJson(const std::string& text, const std::string& origin);
}  // namespace

Preset parsePreset(const std::string& text, const std::string& origin) {
    // A field of the wrong JSON type (a "name" that is an array, say) surfaces from nlohmann as a
    // type_error wherever it is read; it is bad input like any other (found by fuzz_preset).
    try {
        return presetFromJson(text, origin);
    } catch (const json::exception& e) {
        throw InputError("preset '" + origin + "': a field has the wrong type (" + std::string(e.what()) + ")");
    }
}

namespace {
Preset presetFromJson(const std::string& text, const std::string& origin) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        throw InputError("preset '" + origin + "': not JSON (" + std::string(e.what()) + ")");
    }
    if (!j.is_object()) throw InputError("preset '" + origin + "': expected a JSON object");
    static const std::set<std::string> known{"name", "description", "operator", "unit", "level",
                                             "a_star", "b_star", "reference_mm", "focus_context", "shading", "slab"};
    for (const auto& [key, value] : j.items())
        if (!known.count(key)) {
            std::string list;
            for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
            throw InputError("preset '" + origin + "': unknown field '" + key + "'; valid fields: " + list);
        }
    Preset p;
    p.name = j.value("name", std::filesystem::path(origin).stem().string());
    p.description = j.value("description", "");
    if (!j.contains("operator") || !j["operator"].is_string())
        throw InputError("preset '" + origin + "': 'operator' is missing; expected one of dvr, sum-value, …");
    try {
        p.op = parseOperator(j["operator"].get<std::string>());
    } catch (const InputError& e) {
        throw InputError("preset '" + origin + "': " + e.what());
    }
    const std::string unit = j.value("unit", "fraction");
    if (unit != "fraction" && unit != "jnd")
        throw InputError("preset '" + origin + "': unit '" + unit + "'; expected 'fraction' or 'jnd'");
    p.fraction = unit == "fraction";
    if (!j.contains("level")) throw InputError("preset '" + origin + "': 'level' is missing");
    p.tf.operand = operandOf(p.op);
    p.tf.level = pointsFrom(j["level"], "level", origin);
    for (const auto& c : p.tf.level.points)
        if (c.y < 0 || (p.fraction && c.y > 1))
            throw InputError("preset '" + origin + "': level " + std::to_string(c.y) + "; expected " +
                             (p.fraction ? "0 … 1 (fraction of jnd_steps)" : ">= 0 JND"));
    if (j.contains("a_star")) p.tf.a_star = pointsFrom(j["a_star"], "a_star", origin);
    if (j.contains("b_star")) p.tf.b_star = pointsFrom(j["b_star"], "b_star", origin);
    if (j.contains("reference_mm")) {
        if (!j["reference_mm"].is_number() || !(j["reference_mm"].get<double>() > 0))
            throw InputError("preset '" + origin + "': reference_mm " + j["reference_mm"].dump() + "; expected > 0 mm");
        p.reference_mm = j["reference_mm"].get<double>();
    }
    if (j.contains("focus_context")) {
        const auto& fc = j["focus_context"];
        const double f = fc.is_object() ? fc.value("budget_fraction", 400.0 / 962.0) : -1.0;
        if (!(f >= 0 && f < 1))
            throw InputError("preset '" + origin + "': focus_context.budget_fraction " + fc.dump() + "; expected 0 … 1");
        p.context_budget_fraction = f;
    }
    if (j.contains("shading")) {
        const auto& sh = j["shading"];
        const double f = sh.is_object() && sh.contains("limit_fraction") && sh["limit_fraction"].is_number()
                             ? sh["limit_fraction"].get<double>()
                             : -1.0;
        if (!(f > 0 && f <= 1))
            throw InputError("preset '" + origin + "': shading " + sh.dump() +
                             "; expected {\"limit_fraction\": F} with 0 < F <= 1 (of the display's jnd_steps)");
        p.shading_limit_fraction = f;
    }
    if (j.contains("slab")) {
        const auto& sl = j["slab"];
        const double t = sl.is_object() && sl.contains("thickness_mm") && sl["thickness_mm"].is_number()
                             ? sl["thickness_mm"].get<double>()
                             : -1.0;
        if (!(t > 0 && t <= 1000))
            throw InputError("preset '" + origin + "': slab " + sl.dump() + "; expected {\"thickness_mm\": T} with 0 < T <= 1000 mm");
        p.slab_mm = t;
    }
    return p;
}
}  // namespace

Preset loadPreset(const std::filesystem::path& file) {
    return parsePreset(readTextInput(file, "preset"), file.string());
}

std::vector<PresetEntry> listPresets(const std::vector<PresetFolder>& folders, std::vector<std::string>* problems) {
    std::vector<PresetEntry> out;
    for (const PresetFolder& folder : folders) {
        std::error_code ec;
        std::vector<std::filesystem::path> files;
        for (const auto& e : std::filesystem::directory_iterator(folder.path, ec))
            if (e.path().extension() == ".json") files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& file : files) {
            try {
                Preset p = loadPreset(file);
                if (!findPreset(out, p.name)) out.push_back({std::move(p), file, folder.source});
            } catch (const Error& e) {
                if (problems) problems->emplace_back(e.what());
            }
        }
    }
    return out;
}

const PresetEntry* findPreset(const std::vector<PresetEntry>& presets, const std::string& name) {
    for (const PresetEntry& e : presets)
        if (e.preset.name == name) return &e;
    return nullptr;
}

std::string transferFunctionToJson(const TransferFunction& tf, Operator op, const DisplayProfile& profile,
                                   const RenderTables& tables) {
    json j;
    j["operator"] = toString(op);
    j["operand"] = toString(tf.operand);
    j["profile"] = profile.name();
    j["jnd_min"] = profile.jndMin().value;
    j["jnd_max"] = profile.jndMax().value;
    j["jnd_steps"] = profile.jndSteps();
    j["unit"] = "jnd";
    j["level"] = pointsTo(tf.level);
    j["level_fraction"] = pointsTo(tf.level, 1.0 / profile.jndSteps());
    if (tf.a_star) j["a_star"] = pointsTo(*tf.a_star);
    if (tf.b_star) j["b_star"] = pointsTo(*tf.b_star);
    if (tf.context) {
        j["context"] = {{"budget_jnd", tf.context->budget}, {"gradient_level", pointsTo(tf.context->gradient_level)}};
    }
    j["reference_mm"] = tables.reference_mm;
    if (tables.kind == OperatorKind::Dvr) {
        j["sigma_cap_per_mm"] = tables.sigma_cap;
        j["capped_nodes"] = tables.capped_nodes;
    }
    return j.dump(2);
}

}  // namespace hdrvr
