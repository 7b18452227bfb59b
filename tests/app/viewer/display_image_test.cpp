#include "qt_test_env.h"

#include "app/viewer/display_image.h"

#include "hdr/profile_json.h"
#include "hdr/tone_map.h"

#include <gtest/gtest.h>

using namespace hdrvr;
using namespace hdrvr::viewer;

namespace {

DisplayProfile profile(const char* name) {
    return loadDisplayProfile(std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays" / (std::string(name) + ".json"));
}

Image rampImage() {
    Image L(64, 4, 1);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 64; ++x) L.at(x, y) = float(0.05 * std::pow(2.0, x / 4.0));  // 16 stops
    return L;
}

TEST(PreviewImage, GreyEqualsTheToneMapsDriveLevels) {
    const DisplayProfile screen = profile("lcd-desktop-300");
    const Image L = rampImage();
    const QImage img = previewImage(L, {}, {}, screen, ToneMap::LogLinear, 2.0);
    const DriveImage d = toneMapLogLinear(L, screen, 2.0);
    ASSERT_EQ(img.width(), 64);
    for (int x = 0; x < 64; ++x) EXPECT_EQ(qRed(img.pixel(x, 1)), d.ddl[64 + x]) << x;
}

TEST(PreviewImage, MoreStopsAreBrighterAndJndRangeDiffers) {
    const DisplayProfile screen = profile("lcd-desktop-300");
    const Image L = rampImage();
    const double g0 = meanGrey(previewImage(L, {}, {}, screen, ToneMap::LogLinear, 0));
    const double g2 = meanGrey(previewImage(L, {}, {}, screen, ToneMap::LogLinear, 2));
    const double g4 = meanGrey(previewImage(L, {}, {}, screen, ToneMap::LogLinear, 4));
    EXPECT_LT(g0, g2);
    EXPECT_LT(g2, g4);
    const QImage j = previewImage(L, {}, {}, screen, ToneMap::JndRange, 0);
    // The JND-range map uses the whole screen: the darkest pixel is black, the brightest white.
    EXPECT_EQ(qRed(j.pixel(0, 0)), 0);
    EXPECT_EQ(qRed(j.pixel(63, 0)), 255);
}

TEST(PreviewImage, ChromaKeepsTheHue) {
    const DisplayProfile screen = profile("lcd-desktop-300");
    Image L(2, 1, 1, 100.f), a(2, 1, 1, 0.f), b(2, 1, 1, 0.f);
    a.at(1, 0) = 60;  // reddish
    const QImage img = previewImage(L, a, b, screen, ToneMap::LogLinear, 0);
    EXPECT_EQ(qRed(img.pixel(0, 0)), qGreen(img.pixel(0, 0)));
    EXPECT_GT(qRed(img.pixel(1, 0)), qGreen(img.pixel(1, 0)) + 20);
}

TEST(OutputImage, PqFrameCarriesTheCodeValues) {
    const DisplayProfile pq = profile("hdr10-pq-1000");
    const Image L = rampImage();
    const DisplayFrame f = presentFrame(L, pq);
    const QImage img = outputImage(f);
    ASSERT_EQ(img.format(), QImage::Format_RGB30);
    for (int x = 0; x < 64; ++x) {
        const quint32 px = reinterpret_cast<const quint32*>(img.constScanLine(2))[x];
        EXPECT_EQ(px & 0x3FF, f.panel_drive[2 * 64 + x]);
        EXPECT_EQ((px >> 20) & 0x3FF, f.panel_drive[2 * 64 + x]);
    }
}

TEST(OutputImage, DualModulationGivesPanelAndBacklight) {
    const DisplayProfile p = profile("hdr-projector-2700");
    const DisplayFrame f = presentFrame(rampImage(), p);
    const QImage panel = outputImage(f);
    ASSERT_EQ(panel.width(), 64);
    EXPECT_EQ(qGray(panel.pixel(5, 1)), f.panel_drive[64 + 5]);
    const QImage bl = backlightImage(f, p.spec().backlight->drive_bits);
    EXPECT_EQ(bl.width(), f.backlight_cols);
    EXPECT_EQ(bl.height(), f.backlight_rows);
}

TEST(OutputImage, AnEmptyFrameGivesANullImage) {
    EXPECT_TRUE(outputImage(DisplayFrame{}).isNull());
    EXPECT_TRUE(previewImage(Image{}, {}, {}, profile("lcd-desktop-300"), ToneMap::LogLinear, 0).isNull());
}

}  // namespace

namespace {
// The calibration pattern on an 8-bit desktop: each DDL as its nearest 8-bit grey.
TEST(DdlGreyImage, NearestEightBitGrey) {
    struct Row {
        int ddl, maxDdl, grey;
    };
    const Row rows[] = {{0, 255, 0},     {51, 255, 51},    {255, 255, 255}, {0, 1023, 0},   {2, 1023, 0},
                        {3, 1023, 1},    {60, 1023, 15},   {205, 1023, 51}, {1023, 1023, 255}, {4095, 4095, 255},
                        {8, 4095, 0},    {9, 4095, 1},     {2048, 4095, 128}, {300, 255, 255}, {-4, 255, 0},
                        {7, 0, 0}};
    for (const auto& r : rows) EXPECT_EQ(nearestGrey8(r.ddl, r.maxDdl), r.grey) << r.ddl << " of 0.." << r.maxDdl;
    const std::vector<std::uint16_t> px{0, 60, 205, 1023, 2000, 512};
    const QImage img = ddlGreyImage(px, 3, 2, 1023);
    ASSERT_EQ(img.format(), QImage::Format_Grayscale8);
    const int want[] = {0, 15, 51, 255, 255, 128};  // 2000 is beyond 1023: clamped to the top
    for (int i = 0; i < 6; ++i) EXPECT_EQ(qGray(img.pixel(i % 3, i / 3)), want[i]) << i;
    EXPECT_TRUE(ddlGreyImage(px, 4, 2, 1023).isNull());  // sizes do not match
}
}  // namespace
