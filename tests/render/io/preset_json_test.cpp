// Presets: every shipped preset parses and renders the head phantom; fractions transfer between displays; malformed
// presets are refused naming the field.
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/derived_fields.h"
#include "render/head_phantom_volume.h"
#include "render/image_compare.h"
#include "render/io/preset_json.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

namespace hdrvr {
namespace {

namespace fs = std::filesystem;

TEST(Presets, EveryShippedPresetParsesAndRendersTheHeadPhantom) {
    const fs::path dir = fs::path(HDRVR_SOURCE_RESOURCES) / "presets";
    int n = 0;
    const auto p = test::profile();
    // The phantom in HU (skin, soft tissue, bone, air): each preset, with its operator, reference
    // length, focus+context and shading as `hdrvr render --tf NAME` applies them, must give a finite
    // image with content: at least 5 % of the pixels 1 JND or more above black, and 20 or more
    // distinct JND levels (a blank image, a flat block and NaN all fail).
    // The Stanford head's preset is for its stored values (about HU + 1024): it gets the phantom so shifted.
    const Volume hu = headPhantomVolume({48, 48, 40}, {4.8, 4.8, 4.8});
    Volume shifted = hu;
    for (float& v : shifted.hu) v += 1024.0f;
    shifted.values_hu = false;
    const DerivedFields inHu(std::make_shared<Volume>(hu)), stored(std::make_shared<Volume>(shifted));
    Camera cam;
    cam.width = cam.height = 48;
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".json") continue;
        const Preset preset = loadPreset(e.path());
        EXPECT_EQ(preset.name, e.path().stem().string());
        names.insert(preset.name);
        const DerivedFields& f = preset.name.rfind("stanford-", 0) == 0 ? stored : inHu;
        TransferFunction tf = preset.forDisplay(p);
        if (preset.context_budget_fraction) {
            FocusContextOptions fo;
            fo.budget_jnd = std::round(*preset.context_budget_fraction * p.jndSteps());
            tf = focusContextRemap(tf, f, p, fo);
        }
        BindOptions bo;
        bo.reference_mm = preset.reference_mm;
        const RenderTables tables = bind(tf, p, preset.op, f, bo);
        RenderSettings rs;
        rs.shading.enabled = preset.shadingLimitJnd(p) > 0;
        if (rs.shading.enabled) rs.shading.limit_jnd = preset.shadingLimitJnd(p);
        const RenderResult r = CpuRaycaster().render(f, tables, cam, rs);
        EXPECT_EQ(nonFiniteCount(r.luminance), 0u) << preset.name;
        size_t lit = 0;
        for (float v : r.luminance.data) lit += p.levelOf(Luminance{v}) >= 1.0;
        EXPECT_GE(double(lit), 0.05 * double(r.luminance.data.size())) << preset.name;
        EXPECT_GE(jndUsage(r.luminance, p).distinct_levels, 20) << preset.name;
        ++n;
    }
    EXPECT_GE(n, 12);
    // The clinical set: bone, soft tissue, skin + bone, lung, contrast vessels, MIP, thick-slab MIP.
    for (const char* name : {"ct-bone-dvr", "ct-soft-tissue-dvr", "ct-skin-bone-shaded-dvr", "ct-lung-dvr", "ct-angio-dvr", "ct-mip",
                             "ct-thick-slab-mip"})
        EXPECT_TRUE(names.count(name)) << name;
}

TEST(Presets, ShadingIsAFractionOfTheJndBudget) {
    const Preset preset =
        parsePreset(R"({"operator": "dvr", "level": [[0, 0], [100, 1]], "shading": {"limit_fraction": 0.25}})", "inline");
    for (const char* name : {"hdr-projector-2700", "lcd-desktop-300"}) {
        const auto p = test::profile(name);
        EXPECT_DOUBLE_EQ(preset.shadingLimitJnd(p), 0.25 * p.jndSteps()) << name;
    }
    EXPECT_EQ(parsePreset(R"({"operator": "dvr", "level": [[0, 0]]})", "inline").shadingLimitJnd(test::profile()), 0.0);
}

TEST(Presets, ASlabIsItsThickness) {
    const Preset p = parsePreset(R"({"operator": "max-value", "level": [[0, 0], [100, 1]], "slab": {"thickness_mm": 12.5}})", "inline");
    ASSERT_TRUE(p.slab_mm.has_value());
    EXPECT_EQ(*p.slab_mm, 12.5);
    EXPECT_FALSE(parsePreset(R"({"operator": "max-value", "level": [[0, 0]]})", "inline").slab_mm.has_value());
}

TEST(Presets, FractionsTransferBetweenDisplays) {
    const Preset preset = parsePreset(R"({"operator": "max-value", "level": [[0, 0], [100, 0.5], [200, 1]]})", "inline");
    for (const char* name : {"hdr-projector-2700", "lcd-desktop-300", "hdr-led-8500"}) {
        const auto p = test::profile(name);
        const TransferFunction tf = preset.forDisplay(p);
        EXPECT_DOUBLE_EQ(tf.level(100), 0.5 * p.jndSteps()) << name;
        EXPECT_DOUBLE_EQ(tf.level(200), double(p.jndSteps())) << name;
    }
    const Preset jnd = parsePreset(R"({"operator": "dvr", "unit": "jnd", "level": [[0, 300]]})", "inline");
    EXPECT_DOUBLE_EQ(jnd.forDisplay(test::profile("lcd-desktop-300")).level(0), 300.0);
}

TEST(Presets, MalformedPresetsAreRefusedNamingTheField) {
    struct Row { const char* text; const char* needle; } rows[] = {
        {R"({"operator": "dvr", "level": [[0, 0]], "colour": 1})", "unknown field 'colour'"},
        {R"({"operator": "dvrr", "level": [[0, 0]]})", "operator 'dvrr'"},
        {R"({"level": [[0, 0]]})", "'operator' is missing"},
        {R"({"operator": "dvr", "level": [[0, 1.5]]})", "level 1.5"},
        {R"({"operator": "dvr", "level": [[5, 0], [1, 0]]})", "x non-decreasing"},
        {R"({"operator": "dvr", "unit": "nits", "level": [[0, 0]]})", "unit 'nits'"},
        {R"({"operator": "dvr", "level": [[0]]})", "[x, y]"},
        {R"(not json)", "not JSON"},
        {R"({"operator": "dvr", "level": [[0, 0]], "shading": {"limit_fraction": 0}})", "shading"},
        {R"({"operator": "dvr", "level": [[0, 0]], "shading": 0.2})", "limit_fraction"},
        {R"({"operator": "max-value", "level": [[0, 0]], "slab": {"thickness_mm": 0}})", "slab"},
        {R"({"operator": "max-value", "level": [[0, 0]], "slab": 20})", "thickness_mm"},
    };
    for (const auto& r : rows) {
        try {
            parsePreset(r.text, "case");
            ADD_FAILURE() << "accepted: " << r.text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(r.needle), std::string::npos) << e.what();
        }
    }
}

TEST(Presets, TfJsonStatesLevelsInJndAndAsFractions) {
    const auto p = test::profile();
    DerivedFields f(test::constantVolume(2, 2, 2, 0));
    TransferFunction tf;
    tf.level.points = {{0, 479}};
    const RenderTables t = bind(tf, p, Operator::Dvr, f);
    const auto j = nlohmann::json::parse(transferFunctionToJson(tf, Operator::Dvr, p, t));
    EXPECT_EQ(j["operator"], "dvr");
    EXPECT_EQ(j["jnd_steps"], p.jndSteps());
    EXPECT_DOUBLE_EQ(j["level"][0][1].get<double>(), 479.0);
    EXPECT_NEAR(j["level_fraction"][0][1].get<double>(), 479.0 / p.jndSteps(), 1e-12);
    EXPECT_DOUBLE_EQ(j["reference_mm"].get<double>(), 10.0);
}

}  // namespace
}  // namespace hdrvr
