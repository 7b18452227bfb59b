// Presets: every shipped preset parses and binds; fractions transfer between displays; malformed
// presets are refused naming the field.
#include "render/derived_fields.h"
#include "render/io/preset_json.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace hdrvr {
namespace {

namespace fs = std::filesystem;

TEST(Presets, EveryShippedPresetParsesAndBinds) {
    const fs::path dir = fs::path(HDRVR_SOURCE_RESOURCES) / "presets";
    int n = 0;
    const auto p = test::profile();
    DerivedFields f(test::constantVolume(4, 4, 4, 0));
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".json") continue;
        const Preset preset = loadPreset(e.path());
        EXPECT_EQ(preset.name, e.path().stem().string());
        TransferFunction tf = preset.forDisplay(p);
        tf.context.reset();  // focus+context needs a volume with gradients; the level part must bind
        EXPECT_NO_THROW(bind(tf, p, preset.op, f)) << e.path();
        ++n;
    }
    EXPECT_GE(n, 5);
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
