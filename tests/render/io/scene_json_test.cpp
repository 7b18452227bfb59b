// Saved scenes: every field survives a write and a read exactly (numbers with round-trip precision,
// so the scene renders the same rays); malformed scenes are refused with the file, the key, the value
// and what was expected.
#include "core/error.h"
#include "render/io/scene_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <filesystem>
#include <functional>

using namespace hdrvr;

namespace {

// A scene with no field at its default value.
Scene everyField() {
    Scene s;
    s.study = {"/data/head ct/DICOMDIR", "1.2.3.4#2", "1.2.3.4", "1.2.3"};
    s.op = Operator::SumGradient;
    s.tf.operand = Operand::Gradient;
    s.tf.level.points = {{0.0, 0.0}, {12.345678901234567, 100.1}, {400.0, 1.0 / 3.0}};
    s.tf.a_star = PiecewiseLinear{{{0.0, -10.0}, {400.0, 20.0}}};
    s.tf.b_star = PiecewiseLinear{{{0.0, 5.0}, {400.0, -7.25}}};
    s.preset = "my sum";
    s.context_budget_jnd = 321.5;
    s.focus_range = ValueRange{458.5, 2111};
    s.bind.reference_mm = 7.5;
    s.bind.sum_normalization = SumNormalization::ImageMax;
    s.bind.table_size = 2048;
    s.bind.peak_margin_jnd = 0.01;
    s.camera.projection = Camera::Projection::Perspective;
    s.camera.azimuth_deg = -33.3;
    s.camera.elevation_deg = 12.0 / 7.0;
    s.camera.zoom = 1.7;
    s.camera.fov_deg = 40;
    s.camera.width = 96;
    s.camera.height = 80;
    s.renderer = "vtk-gpu";
    s.settings.step_voxels = 0.5;
    s.settings.preintegrate = false;
    s.settings.early_termination = 0.01;
    s.settings.empty_space_skipping = false;
    s.settings.split_at_cells = false;
    s.settings.cubic_cells = true;
    s.settings.cubic_max_step_voxels = 0.125;
    s.settings.shading = {true, 45.5, 0.25, 0.6, 0.3, 16};
    s.settings.cuts.crop = CropBox{{-50.5, -40, -30}, {50, 40.25, 30}};
    s.settings.cuts.clips = {{{1, 0, 0}, 3.5}, {{0, -0.5, 0.5}, -2}};
    s.settings.cuts.slab = Slab{{1, 2, 3}, 12.5, Vec3{0, 0, 1}};
    s.profile = "lcd-medical-800";
    s.jnd_steps = 700;
    s.factorization = "seetzen";
    s.tone_map = "jnd-range";
    s.exposure_stops = -1.25;
    s.preview_screen = "lcd-desktop-300";
    return s;
}

void expectSame(const Scene& a, const Scene& b) {
    EXPECT_EQ(a.study, b.study);
    EXPECT_EQ(a.op, b.op);
    EXPECT_EQ(a.tf, b.tf);
    EXPECT_EQ(a.preset, b.preset);
    EXPECT_EQ(a.context_budget_jnd, b.context_budget_jnd);
    EXPECT_EQ(a.focus_range, b.focus_range);
    EXPECT_EQ(a.bind.reference_mm, b.bind.reference_mm);
    EXPECT_EQ(a.bind.sum_normalization, b.bind.sum_normalization);
    EXPECT_EQ(a.bind.table_size, b.bind.table_size);
    EXPECT_EQ(a.bind.peak_margin_jnd, b.bind.peak_margin_jnd);
    EXPECT_EQ(a.camera, b.camera);
    EXPECT_EQ(a.renderer, b.renderer);
    const RenderSettings &x = a.settings, &y = b.settings;
    EXPECT_EQ(x.step_voxels, y.step_voxels);
    EXPECT_EQ(x.preintegrate, y.preintegrate);
    EXPECT_EQ(x.early_termination, y.early_termination);
    EXPECT_EQ(x.empty_space_skipping, y.empty_space_skipping);
    EXPECT_EQ(x.split_at_cells, y.split_at_cells);
    EXPECT_EQ(x.cubic_cells, y.cubic_cells);
    EXPECT_EQ(x.cubic_max_step_voxels, y.cubic_max_step_voxels);
    EXPECT_EQ(x.shading.enabled, y.shading.enabled);
    EXPECT_EQ(x.shading.limit_jnd, y.shading.limit_jnd);
    EXPECT_EQ(x.shading.ambient, y.shading.ambient);
    EXPECT_EQ(x.shading.diffuse, y.shading.diffuse);
    EXPECT_EQ(x.shading.specular, y.shading.specular);
    EXPECT_EQ(x.shading.shininess, y.shading.shininess);
    EXPECT_EQ(x.cuts, y.cuts);
    EXPECT_EQ(a.profile, b.profile);
    EXPECT_EQ(a.jnd_steps, b.jnd_steps);
    EXPECT_EQ(a.factorization, b.factorization);
    EXPECT_EQ(a.tone_map, b.tone_map);
    EXPECT_EQ(a.exposure_stops, b.exposure_stops);
    EXPECT_EQ(a.preview_screen, b.preview_screen);
}

// The message of the InputError parseScene throws for `text`, "" when it parses.
std::string refusal(const std::string& text) {
    try {
        parseScene(text, "bad.hdrvr.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// everyField() as JSON with `edit` applied.
std::string edited(const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(sceneToJson(everyField()));
    edit(j);
    return j.dump();
}

}  // namespace

TEST(SceneJson, EveryFieldSurvivesWriteAndRead) {
    const Scene s = everyField();
    const std::string text = sceneToJson(s);
    const Scene back = parseScene(text, "scene.hdrvr.json");
    expectSame(s, back);
    EXPECT_EQ(sceneToJson(back), text) << "writing what was read gives the same text";
    // The defaults too: focus+context off, no chroma, no cuts, a slab without its own normal.
    Scene plain;
    plain.camera.width = plain.camera.height = 64;
    plain.settings.cuts.slab = Slab{{0, 0, 0}, 5, std::nullopt};
    const Scene plainBack = parseScene(sceneToJson(plain), "plain");
    expectSame(plain, plainBack);
    EXPECT_FALSE(plainBack.context_budget_jnd);
    EXPECT_FALSE(plainBack.focus_range);
    EXPECT_FALSE(plainBack.tf.a_star);
    EXPECT_FALSE(plainBack.settings.cuts.slab->normal);
}

TEST(SceneJson, SaveIsAtomicAndLoadsBack) {
    const auto dir = std::filesystem::temp_directory_path() / ("hdrvr-scene-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto file = dir / "a.hdrvr.json";
    saveScene(everyField(), file);
    expectSame(loadScene(file), everyField());
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1u) << "no temporary file is left beside the scene";
    EXPECT_THROW(saveScene(everyField(), dir / "missing-folder" / "b.hdrvr.json"), Error);
    EXPECT_THROW(loadScene(dir / "none.hdrvr.json"), InputError);
    std::filesystem::remove_all(dir);
}

TEST(SceneJson, TfKeepsItsFractionOnAnotherDisplay) {
    const Scene s = everyField();  // levels in JND of a 700-JND display, budget 321.5
    EXPECT_EQ(s.levelsFor(700), s.tf);
    const TransferFunction on1400 = s.levelsFor(1400);
    ASSERT_EQ(on1400.level.points.size(), s.tf.level.points.size());
    for (size_t i = 0; i < on1400.level.points.size(); ++i) {
        EXPECT_DOUBLE_EQ(on1400.level.points[i].y, 2 * s.tf.level.points[i].y) << i;
        EXPECT_EQ(on1400.level.points[i].x, s.tf.level.points[i].x) << i;
    }
    EXPECT_DOUBLE_EQ(*s.budgetFor(1400), 643.0);
    EXPECT_DOUBLE_EQ(*s.budgetFor(350), 160.75);
    EXPECT_DOUBLE_EQ(*s.budgetFor(100), 321.5 / 7);
}

TEST(SceneJson, RefusesMalformedScenesNamingKeyValueAndExpectation) {
    struct Row {
        const char* what;
        std::function<void(nlohmann::json&)> edit;
        std::vector<std::string> says;
    };
    const std::vector<Row> rows = {
        {"unknown top-level key", [](auto& j) { j["colour"] = 1; }, {"unknown key 'colour'", "valid keys", "camera", "display"}},
        {"unknown nested key", [](auto& j) { j["camera"]["roll_deg"] = 3; }, {"unknown key 'camera.roll_deg'", "azimuth_deg", "fov_deg"}},
        {"another format", [](auto& j) { j["format"] = "paraview-state"; }, {"format", "\"paraview-state\"", "hdrvr-scene"}},
        {"a newer version", [](auto& j) { j["version"] = 2; }, {"version 2", "expected 1"}},
        {"zoom of the wrong type", [](auto& j) { j["camera"]["zoom"] = "big"; }, {"camera.zoom \"big\"", "zoom > 0"}},
        {"negative zoom", [](auto& j) { j["camera"]["zoom"] = -1; }, {"camera.zoom -1", "zoom > 0"}},
        {"size missing", [](auto& j) { j["camera"].erase("width"); }, {"'camera.width' is missing", "integer 1 … 16384"}},
        {"size zero", [](auto& j) { j["camera"]["height"] = 0; }, {"camera.height 0", "integer 1 … 16384"}},
        {"unknown operator", [](auto& j) { j["operator"] = "mip2"; }, {"operator \"mip2\"", "one of dvr", "sum-value"}},
        {"operand not the operator's", [](auto& j) { j["tf"]["operand"] = "value"; }, {"tf.operand \"value\"", "\"gradient\""}},
        {"levels not pairs", [](auto& j) { j["tf"]["level"] = nlohmann::json::array({1, 2}); }, {"tf.level [1,2]", "[x, y]"}},
        {"negative level", [](auto& j) { j["tf"]["level"][1][1] = -3; }, {"tf.level", ">= 0 JND"}},
        {"x decreasing", [](auto& j) { j["tf"]["level"][2][0] = -1; }, {"tf.level"}},
        {"empty crop box", [](auto& j) { j["cuts"]["crop_mm"]["lo"][0] = 60; }, {"cuts.crop_mm", "lo <= hi"}},
        {"crop corner not a point", [](auto& j) { j["cuts"]["crop_mm"]["hi"] = "far"; }, {"cuts.crop_mm.hi \"far\"", "[x, y, z]"}},
        {"zero clip normal", [](auto& j) { j["cuts"]["clips"][0]["normal"] = {0, 0, 0}; }, {"cuts.clips[0].normal [0,0,0]", "non-zero"}},
        {"seven clip planes", [](auto& j) { for (int i = 0; i < 5; ++i) j["cuts"]["clips"].push_back(j["cuts"]["clips"][0]); },
         {"cuts.clips", "at most 6"}},
        {"slab without thickness", [](auto& j) { j["cuts"]["slab"]["thickness_mm"] = 0; }, {"cuts.slab.thickness_mm 0", "> 0 mm"}},
        {"step too fine", [](auto& j) { j["render"]["step_voxels"] = 0.001; }, {"render.step_voxels 0.001", "1/32 … 64"}},
        {"cubic max step negative", [](auto& j) { j["render"]["cubic_max_step_voxels"] = -0.125; },
         {"render.cubic_max_step_voxels -0.125", "0 (the exact maximum)", "1/32 … 64"}},
        {"shading flag not boolean", [](auto& j) { j["render"]["shading"]["enabled"] = "yes"; }, {"render.shading.enabled \"yes\"", "true or false"}},
        {"unknown tone map", [](auto& j) { j["display"]["tone_map"] = "reinhard"; }, {"display.tone_map \"reinhard\"", "log-linear", "jnd-range"}},
        {"exposure out of range", [](auto& j) { j["display"]["exposure_stops"] = 12; }, {"display.exposure_stops 12", "−8 … +8"}},
        {"no profile", [](auto& j) { j["display"]["profile"] = ""; }, {"display.profile \"\"", "profile's name or file"}},
        {"unknown sum normalisation", [](auto& j) { j["bind"]["sum_normalization"] = "max"; }, {"bind.sum_normalization \"max\"", "image-max"}},
        {"no study", [](auto& j) { j.erase("study"); }, {"'study' is missing"}},
        {"study path not text", [](auto& j) { j["study"]["path"] = 5; }, {"study.path 5", "a string"}},
        {"focus+context budget negative", [](auto& j) { j["focus_context"]["budget_jnd"] = -1; }, {"focus_context.budget_jnd -1", ">= 0 JND"}},
        {"focus range reversed", [](auto& j) { j["focus_context"]["focus_range"] = {900, 300}; }, {"focus_context.focus_range", "lo < hi"}},
    };
    for (const Row& r : rows) {
        const std::string msg = refusal(edited(r.edit));
        ASSERT_FALSE(msg.empty()) << r.what << ": accepted";
        EXPECT_NE(msg.find("scene 'bad.hdrvr.json'"), std::string::npos) << r.what << ": " << msg;
        for (const std::string& s : r.says) EXPECT_NE(msg.find(s), std::string::npos) << r.what << ": '" << s << "' not in: " << msg;
    }
    EXPECT_NE(refusal("{\"format\": ").find("not JSON"), std::string::npos);
    EXPECT_NE(refusal("[1, 2]").find("a JSON object"), std::string::npos);
}
