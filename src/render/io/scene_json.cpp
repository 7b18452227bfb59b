#include "render/io/scene_json.h"

#include "core/error.h"
#include "core/output_set.h"
#include "core/text_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace hdrvr {

namespace {

using nlohmann::json;

json pointsJson(const PiecewiseLinear& p) {
    json a = json::array();
    for (const auto& c : p.points) a.push_back({c.x, c.y});
    return a;
}

json vec(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

const char* toString(SumNormalization n) { return n == SumNormalization::ImageMax ? "image-max" : "reference-length"; }

// Typed reads of one scene file: every failure names the file, the key path, the value and what was expected.
class Reader {
public:
    explicit Reader(std::string origin) : origin_(std::move(origin)) {}

    [[noreturn]] void fail(const std::string& key, const json& value, const std::string& expected) const {
        throw InputError("scene '" + origin_ + "': " + key + " " + value.dump() + "; expected " + expected);
    }
    [[noreturn]] void fail(const std::string& message) const { throw InputError("scene '" + origin_ + "': " + message); }

    // `j` at `key` is an object whose keys are all in `known`.
    const json& object(const json& j, const std::string& key, const std::vector<std::string>& known) const {
        if (!j.is_object()) fail(key.empty() ? "the file" : key, j, "a JSON object");
        for (const auto& [k, v] : j.items())
            if (std::find(known.begin(), known.end(), k) == known.end()) {
                std::string list;
                for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
                fail("unknown key '" + join(key, k) + "'; valid keys" + (key.empty() ? "" : " of " + key) + ": " + list);
            }
        return j;
    }
    const json& member(const json& j, const std::string& parent, const std::string& k) const {
        if (!j.contains(k)) fail("'" + join(parent, k) + "' is missing");
        return j[k];
    }
    double number(const json& j, const std::string& parent, const std::string& k, std::optional<double> fallback,
                  const std::function<bool(double)>& ok, const std::string& expected) const {
        if (!j.contains(k)) {
            if (!fallback) fail("'" + join(parent, k) + "' is missing; expected " + expected);
            return *fallback;
        }
        const json& v = j[k];
        if (!v.is_number() || !std::isfinite(v.get<double>()) || !ok(v.get<double>())) fail(join(parent, k), v, expected);
        return v.get<double>();
    }
    int integer(const json& j, const std::string& parent, const std::string& k, std::optional<int> fallback, int lo, int hi) const {
        const std::string expected = "an integer " + std::to_string(lo) + " … " + std::to_string(hi);
        if (!j.contains(k)) {
            if (!fallback) fail("'" + join(parent, k) + "' is missing; expected " + expected);
            return *fallback;
        }
        const json& v = j[k];
        if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) fail(join(parent, k), v, expected);
        return int(v.get<long long>());
    }
    bool boolean(const json& j, const std::string& parent, const std::string& k, bool fallback) const {
        if (!j.contains(k)) return fallback;
        if (!j[k].is_boolean()) fail(join(parent, k), j[k], "true or false");
        return j[k].get<bool>();
    }
    std::string string(const json& j, const std::string& parent, const std::string& k, std::optional<std::string> fallback,
                       const std::vector<std::string>& choices = {}) const {
        std::string expected = "a string";
        if (!choices.empty()) {
            expected = "one of";
            for (const auto& c : choices) expected += (&c == &choices.front() ? " " : ", ") + c;
        }
        if (!j.contains(k)) {
            if (!fallback) fail("'" + join(parent, k) + "' is missing; expected " + expected);
            return *fallback;
        }
        const json& v = j[k];
        if (!v.is_string() || (!choices.empty() && std::find(choices.begin(), choices.end(), v.get<std::string>()) == choices.end()))
            fail(join(parent, k), v, expected);
        return v.get<std::string>();
    }
    Vec3 vector(const json& j, const std::string& parent, const std::string& k) const {
        const json& v = member(j, parent, k);
        if (!v.is_array() || v.size() != 3 || !std::all_of(v.begin(), v.end(), [](const json& e) {
                return e.is_number() && std::isfinite(e.get<double>());
            }))
            fail(join(parent, k), v, "[x, y, z] (three finite numbers, mm or a direction in LPS)");
        return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    }
    PiecewiseLinear points(const json& j, const std::string& parent, const std::string& k) const {
        const json& v = member(j, parent, k);
        const std::string expected = "an array of [x, y] number pairs with x not decreasing";
        if (!v.is_array()) fail(join(parent, k), v, expected);
        PiecewiseLinear p;
        for (const auto& e : v) {
            if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number()) fail(join(parent, k), v, expected);
            p.points.push_back({e[0].get<double>(), e[1].get<double>()});
        }
        try {
            p.validate(join(parent, k));
        } catch (const InputError& e) {
            fail(e.what());
        }
        return p;
    }
    static std::string join(const std::string& parent, const std::string& k) { return parent.empty() ? k : parent + "." + k; }

private:
    std::string origin_;
};

const auto positive = [](double x) { return x > 0; };
const auto nonNegative = [](double x) { return x >= 0; };
const auto any = [](double) { return true; };

Scene sceneFromJson(const json& root, const Reader& r) {
    r.object(root, "", {"format", "version", "study", "operator", "tf", "focus_context", "bind", "camera", "render", "cuts", "display"});
    if (r.string(root, "", "format", std::nullopt) != kSceneFormat)
        r.fail("format", root["format"], std::string("\"") + kSceneFormat + "\"");
    const json& version = r.member(root, "", "version");
    if (!version.is_number_integer() || version.get<long long>() != kSceneVersion)
        r.fail("version", version, std::to_string(kSceneVersion) + " (the scene version this build reads)");
    Scene s;

    const json& st = r.object(r.member(root, "", "study"), "study", {"path", "series", "series_uid", "study_uid"});
    s.study.path = r.string(st, "study", "path", std::nullopt);
    s.study.series = r.string(st, "study", "series", std::string());
    s.study.seriesUid = r.string(st, "study", "series_uid", std::string());
    s.study.studyUid = r.string(st, "study", "study_uid", std::string());

    std::vector<std::string> operators;
    for (const OperatorInfo& i : kOperators) operators.emplace_back(i.name);
    s.op = parseOperator(r.string(root, "", "operator", std::nullopt, operators));

    const json& tf = r.object(r.member(root, "", "tf"), "tf", {"preset", "operand", "unit", "level", "a_star", "b_star"});
    s.preset = r.string(tf, "tf", "preset", std::string());
    const std::string operand = r.string(tf, "tf", "operand", std::string(toString(operandOf(s.op))), {"value", "gradient", "product"});
    s.tf.operand = parseOperand(operand);
    if (s.tf.operand != operandOf(s.op))
        r.fail("tf.operand", tf["operand"], std::string("\"") + toString(operandOf(s.op)) + "\" (the operand of operator " + toString(s.op) + ")");
    r.string(tf, "tf", "unit", std::string("jnd"), {"jnd"});
    s.tf.level = r.points(tf, "tf", "level");
    for (const auto& c : s.tf.level.points)
        if (c.y < 0) r.fail("tf.level", tf["level"], "levels >= 0 JND");
    if (tf.contains("a_star")) s.tf.a_star = r.points(tf, "tf", "a_star");
    if (tf.contains("b_star")) s.tf.b_star = r.points(tf, "tf", "b_star");

    if (root.contains("focus_context")) {
        const json& fc = r.object(root["focus_context"], "focus_context", {"budget_jnd", "focus_range"});
        s.context_budget_jnd = r.number(fc, "focus_context", "budget_jnd", std::nullopt, nonNegative, "a budget >= 0 JND");
        if (fc.contains("focus_range")) {
            const json& v = fc["focus_range"];
            if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
                !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()) || !(v[0].get<double>() < v[1].get<double>()))
                r.fail("focus_context.focus_range", v, "[lo, hi], finite value units with lo < hi");
            s.focus_range = ValueRange{v[0].get<double>(), v[1].get<double>()};
        }
    }

    if (root.contains("bind")) {
        const json& b = r.object(root["bind"], "bind", {"reference_mm", "sum_normalization", "table_size", "peak_margin_jnd"});
        s.bind.reference_mm = r.number(b, "bind", "reference_mm", 0.0, nonNegative, "a length >= 0 mm (0: the operator's default)");
        s.bind.sum_normalization = r.string(b, "bind", "sum_normalization", std::string("reference-length"),
                                            {"reference-length", "image-max"}) == "image-max"
                                       ? SumNormalization::ImageMax
                                       : SumNormalization::ReferenceLength;
        s.bind.table_size = r.integer(b, "bind", "table_size", BindOptions{}.table_size, 2, 1 << 20);
        s.bind.peak_margin_jnd = r.number(b, "bind", "peak_margin_jnd", BindOptions{}.peak_margin_jnd, nonNegative, "a margin >= 0 JND");
    }

    const json& cam = r.object(r.member(root, "", "camera"), "camera",
                               {"projection", "azimuth_deg", "elevation_deg", "zoom", "fov_deg", "width", "height"});
    s.camera.projection = r.string(cam, "camera", "projection", std::string("orthographic"), {"orthographic", "perspective"}) == "perspective"
                              ? Camera::Projection::Perspective
                              : Camera::Projection::Orthographic;
    s.camera.azimuth_deg = r.number(cam, "camera", "azimuth_deg", 0.0, any, "degrees (a finite number)");
    s.camera.elevation_deg = r.number(cam, "camera", "elevation_deg", 0.0, any, "degrees (a finite number)");
    s.camera.zoom = r.number(cam, "camera", "zoom", 1.0, positive, "a zoom > 0 (1 fits the volume)");
    s.camera.fov_deg = r.number(cam, "camera", "fov_deg", Camera{}.fov_deg, [](double x) { return x > 0 && x < 170; },
                                "a field of view in (0, 170) degrees");
    s.camera.width = r.integer(cam, "camera", "width", std::nullopt, 1, 16384);
    s.camera.height = r.integer(cam, "camera", "height", std::nullopt, 1, 16384);

    if (root.contains("render")) {
        const json& rj = r.object(root["render"], "render",
                                  {"renderer", "step_voxels", "preintegrate", "early_termination", "empty_space_skipping",
                                   "split_at_cells", "cubic_cells", "cubic_max_step_voxels", "shading"});
        RenderSettings& rs = s.settings;
        s.renderer = r.string(rj, "render", "renderer", s.renderer);
        rs.step_voxels = r.number(rj, "render", "step_voxels", rs.step_voxels, [](double x) { return x >= kMinStepVoxels && x <= 64; },
                                  "a step of 1/32 … 64 voxels");
        rs.preintegrate = r.boolean(rj, "render", "preintegrate", rs.preintegrate);
        rs.early_termination = r.number(rj, "render", "early_termination", rs.early_termination,
                                        [](double x) { return x >= 0 && x < 1; }, "a transmittance in [0, 1)");
        rs.empty_space_skipping = r.boolean(rj, "render", "empty_space_skipping", rs.empty_space_skipping);
        rs.split_at_cells = r.boolean(rj, "render", "split_at_cells", rs.split_at_cells);
        rs.cubic_cells = r.boolean(rj, "render", "cubic_cells", rs.cubic_cells);
        rs.cubic_max_step_voxels = r.number(rj, "render", "cubic_max_step_voxels", rs.cubic_max_step_voxels,
                                            [](double x) { return x == 0 || (x >= kMinStepVoxels && x <= 64); },
                                            "0 (the exact maximum) or a step of 1/32 … 64 voxels");
        if (rj.contains("shading")) {
            const json& sh = r.object(rj["shading"], "render.shading",
                                      {"enabled", "limit_jnd", "ambient", "diffuse", "specular", "shininess"});
            Shading& d = rs.shading;
            d.enabled = r.boolean(sh, "render.shading", "enabled", false);
            d.limit_jnd = r.number(sh, "render.shading", "limit_jnd", d.limit_jnd, nonNegative, "a limit >= 0 JND");
            d.ambient = r.number(sh, "render.shading", "ambient", d.ambient, nonNegative, "a weight >= 0");
            d.diffuse = r.number(sh, "render.shading", "diffuse", d.diffuse, nonNegative, "a weight >= 0");
            d.specular = r.number(sh, "render.shading", "specular", d.specular, nonNegative, "a weight >= 0");
            d.shininess = r.number(sh, "render.shading", "shininess", d.shininess, nonNegative, "an exponent >= 0");
        }
    }

    if (root.contains("cuts")) {
        const json& c = r.object(root["cuts"], "cuts", {"crop_mm", "clips", "slab"});
        Cuts& cuts = s.settings.cuts;
        if (c.contains("crop_mm")) {
            const json& box = r.object(c["crop_mm"], "cuts.crop_mm", {"lo", "hi"});
            cuts.crop = CropBox{r.vector(box, "cuts.crop_mm", "lo"), r.vector(box, "cuts.crop_mm", "hi")};
            for (int d = 0; d < 3; ++d)
                if (!(cuts.crop->lo[d] <= cuts.crop->hi[d])) r.fail("cuts.crop_mm", c["crop_mm"], "lo <= hi on every axis (mm, LPS)");
        }
        if (c.contains("clips")) {
            const json& clips = c["clips"];
            if (!clips.is_array() || clips.size() > size_t(kMaxClipPlanes))
                r.fail("cuts.clips", clips, "an array of at most " + std::to_string(kMaxClipPlanes) + " {\"normal\", \"offset\"} planes");
            for (size_t i = 0; i < clips.size(); ++i) {
                const std::string key = "cuts.clips[" + std::to_string(i) + "]";
                const json& h = r.object(clips[i], key, {"normal", "offset"});
                HalfSpace hs{r.vector(h, key, "normal"), r.number(h, key, "offset", std::nullopt, any, "an offset (mm times |normal|)")};
                if (hs.normal == Vec3{0, 0, 0}) r.fail(key + ".normal", h["normal"], "a non-zero vector");
                cuts.clips.push_back(hs);
            }
        }
        if (c.contains("slab")) {
            const json& sl = r.object(c["slab"], "cuts.slab", {"centre_mm", "thickness_mm", "normal"});
            Slab slab;
            slab.centre = r.vector(sl, "cuts.slab", "centre_mm");
            slab.thickness_mm = r.number(sl, "cuts.slab", "thickness_mm", std::nullopt, positive, "a thickness > 0 mm");
            if (sl.contains("normal")) {
                slab.normal = r.vector(sl, "cuts.slab", "normal");
                if (*slab.normal == Vec3{0, 0, 0}) r.fail("cuts.slab.normal", sl["normal"], "a non-zero vector (absent: the viewing direction)");
            }
            cuts.slab = slab;
        }
    }
    try {
        checkRenderSettings(s.settings);
    } catch (const InputError& e) {
        r.fail(e.what());
    }

    const json& d = r.object(r.member(root, "", "display"), "display",
                             {"profile", "jnd_steps", "factorization", "tone_map", "exposure_stops", "preview_screen"});
    s.profile = r.string(d, "display", "profile", std::nullopt);
    if (s.profile.empty()) r.fail("display.profile", d["profile"], "a display profile's name or file");
    s.jnd_steps = r.integer(d, "display", "jnd_steps", std::nullopt, 1, 1 << 20);
    s.factorization = r.string(d, "display", "factorization", s.factorization, {"jnd-optimal", "seetzen"});
    s.tone_map = r.string(d, "display", "tone_map", s.tone_map, {"log-linear", "jnd-range"});
    s.exposure_stops = r.number(d, "display", "exposure_stops", 0.0, [](double x) { return x >= -8 && x <= 8; }, "−8 … +8 stops");
    s.preview_screen = r.string(d, "display", "preview_screen", std::string());
    return s;
}

}  // namespace

TransferFunction Scene::levelsFor(int steps) const {
    TransferFunction out = tf;
    if (steps == jnd_steps) return out;
    const double k = double(steps) / std::max(1, jnd_steps);
    for (auto& c : out.level.points) c.y *= k;
    return out;
}

std::optional<double> Scene::budgetFor(int steps) const {
    if (!context_budget_jnd || steps == jnd_steps) return context_budget_jnd;
    return std::min(*context_budget_jnd * double(steps) / std::max(1, jnd_steps), double(steps - 1));
}

std::string sceneToJson(const Scene& s) {
    json j;
    j["format"] = kSceneFormat;
    j["version"] = kSceneVersion;
    j["study"] = {{"path", s.study.path}, {"series", s.study.series}, {"series_uid", s.study.seriesUid}, {"study_uid", s.study.studyUid}};
    j["operator"] = toString(s.op);
    json tf = {{"preset", s.preset}, {"operand", toString(s.tf.operand)}, {"unit", "jnd"}, {"level", pointsJson(s.tf.level)}};
    if (s.tf.a_star) tf["a_star"] = pointsJson(*s.tf.a_star);
    if (s.tf.b_star) tf["b_star"] = pointsJson(*s.tf.b_star);
    j["tf"] = tf;
    if (s.context_budget_jnd) {
        j["focus_context"] = {{"budget_jnd", *s.context_budget_jnd}};
        if (s.focus_range) j["focus_context"]["focus_range"] = json::array({s.focus_range->lo, s.focus_range->hi});
    }
    j["bind"] = {{"reference_mm", s.bind.reference_mm},
                 {"sum_normalization", toString(s.bind.sum_normalization)},
                 {"table_size", s.bind.table_size},
                 {"peak_margin_jnd", s.bind.peak_margin_jnd}};
    const Camera& c = s.camera;
    j["camera"] = {{"projection", c.projection == Camera::Projection::Perspective ? "perspective" : "orthographic"},
                   {"azimuth_deg", c.azimuth_deg}, {"elevation_deg", c.elevation_deg}, {"zoom", c.zoom},
                   {"fov_deg", c.fov_deg}, {"width", c.width}, {"height", c.height}};
    const RenderSettings& rs = s.settings;
    const Shading& sh = rs.shading;
    j["render"] = {{"renderer", s.renderer},
                   {"step_voxels", rs.step_voxels},
                   {"preintegrate", rs.preintegrate},
                   {"early_termination", rs.early_termination},
                   {"empty_space_skipping", rs.empty_space_skipping},
                   {"split_at_cells", rs.split_at_cells},
                   {"cubic_cells", rs.cubic_cells},
                   {"cubic_max_step_voxels", rs.cubic_max_step_voxels},
                   {"shading", {{"enabled", sh.enabled}, {"limit_jnd", sh.limit_jnd}, {"ambient", sh.ambient},
                                {"diffuse", sh.diffuse}, {"specular", sh.specular}, {"shininess", sh.shininess}}}};
    json cuts = json::object();
    if (rs.cuts.crop) cuts["crop_mm"] = {{"lo", vec(rs.cuts.crop->lo)}, {"hi", vec(rs.cuts.crop->hi)}};
    if (!rs.cuts.clips.empty()) {
        json clips = json::array();
        for (const HalfSpace& h : rs.cuts.clips) clips.push_back({{"normal", vec(h.normal)}, {"offset", h.offset}});
        cuts["clips"] = clips;
    }
    if (rs.cuts.slab) {
        json slab = {{"centre_mm", vec(rs.cuts.slab->centre)}, {"thickness_mm", rs.cuts.slab->thickness_mm}};
        if (rs.cuts.slab->normal) slab["normal"] = vec(*rs.cuts.slab->normal);
        cuts["slab"] = slab;
    }
    j["cuts"] = cuts;
    j["display"] = {{"profile", s.profile}, {"jnd_steps", s.jnd_steps}, {"factorization", s.factorization},
                    {"tone_map", s.tone_map}, {"exposure_stops", s.exposure_stops}, {"preview_screen", s.preview_screen}};
    // Replace, not throw, on a path that is not UTF-8: the scene still saves and names it as best it can.
    return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

Scene parseScene(const std::string& text, const std::string& origin) {
    const Reader r(origin);
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        r.fail("not JSON (" + std::string(e.what()) + ")");
    }
    try {
        return sceneFromJson(j, r);
    } catch (const json::exception& e) {  // a type the checks above did not foresee: bad input all the same
        r.fail("a key has the wrong type (" + std::string(e.what()) + ")");
    }
}

Scene loadScene(const std::filesystem::path& file) { return parseScene(readTextInput(file, "scene"), file.string()); }

void saveScene(const Scene& scene, const std::filesystem::path& file) { writeFileAtomically(file, sceneToJson(scene)); }

}  // namespace hdrvr
