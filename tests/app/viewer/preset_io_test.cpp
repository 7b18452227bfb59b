#include "app/viewer/preset_io.h"

#include "hdr/io/profile_json.h"
#include "render/io/preset_json.h"

#include <gtest/gtest.h>

using namespace hdrvr;
using namespace hdrvr::viewer;

namespace {

DisplayProfile profile(const char* name) {
    return loadDisplayProfile(std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays" / (std::string(name) + ".json"));
}

TEST(PresetIo, SavedPresetsLoadBackAndTransferByJndFraction) {
    const DisplayProfile projector = profile("hdr-projector-2700"), lcd = profile("lcd-desktop-300");
    TransferFunction tf;
    tf.operand = Operand::Value;
    tf.level.points = {{-100, 0}, {300, 0.25 * projector.jndSteps()}, {1500, double(projector.jndSteps())}};
    tf.a_star = PiecewiseLinear{{{-100, 10}, {1500, -20}}};
    const Preset p = makePreset("bone", Operator::Dvr, tf, projector, 400.0, 12);
    const Preset back = parsePreset(presetToJson(p), "test");
    EXPECT_EQ(back.op, Operator::Dvr);
    EXPECT_DOUBLE_EQ(back.reference_mm, 12);
    ASSERT_TRUE(back.context_budget_fraction);
    EXPECT_NEAR(*back.context_budget_fraction * projector.jndSteps(), 400.0, 1e-9);
    const TransferFunction onLcd = back.forDisplay(lcd);
    ASSERT_EQ(onLcd.level.points.size(), 3u);
    EXPECT_NEAR(onLcd.level.points[1].y, 0.25 * lcd.jndSteps(), 1e-9);
    EXPECT_NEAR(onLcd.level.points[2].y, lcd.jndSteps(), 1e-9);
    ASSERT_TRUE(onLcd.a_star);
    EXPECT_DOUBLE_EQ(onLcd.a_star->points[1].y, -20) << "chroma is not scaled";
}

TEST(PresetIo, AnUnwritableFileThrowsNamingIt) {
    const Preset p = makePreset("x", Operator::MaxValue, TransferFunction{}, profile("lcd-desktop-300"), std::nullopt);
    try {
        savePreset(p, "/proc/no-such-dir/x.json");
        FAIL() << "expected hdrvr::Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/proc/no-such-dir/x.json"), std::string::npos) << e.what();
    }
}

}  // namespace
