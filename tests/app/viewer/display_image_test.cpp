#include "qt_test_env.h"

#include "app/viewer/display_image.h"
#include "app/viewer/show_image.h"

#include "core/error.h"
#include "hdr/io/profile_json.h"
#include "hdr/display/tone_map.h"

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
    const QImage img = outputImage(f, pq);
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
    const QImage panel = outputImage(f, p);
    ASSERT_EQ(panel.width(), 64);
    EXPECT_EQ(qGray(panel.pixel(5, 1)), f.panel_drive[64 + 5]);
    const QImage bl = backlightImage(f, *p.spec().backlight);
    EXPECT_EQ(bl.width(), f.backlight_cols);
    EXPECT_EQ(bl.height(), f.backlight_rows);
}

TEST(OutputImage, AnEmptyFrameGivesANullImage) {
    EXPECT_TRUE(outputImage(DisplayFrame{}, profile("hdr10-pq-1000")).isNull());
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

namespace {
// The image a window paints for a screen: 10-bit codes unchanged on a 10-bit screen, the ordered
// dither of hdr/screen_levels.h on an 8-bit one, 8-bit codes as they are on either.
TEST(ScreenImage, TenBitCodesExactOnTenBitsAndDitheredOnEight) {
    std::vector<std::uint16_t> codes(1024 * 8);
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = std::uint16_t(i % 1024);
    const QImage deep = screenImage(codes, 1024, 8, 10, 10, ScreenDither::Ordered);
    ASSERT_EQ(deep.format(), QImage::Format_RGB30);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 1024; ++x) {
            const quint32 px = reinterpret_cast<const quint32*>(deep.constScanLine(y))[x];
            ASSERT_EQ((px >> 20) & 0x3FF, quint32(x));
            ASSERT_EQ((px >> 10) & 0x3FF, quint32(x));
            ASSERT_EQ(px & 0x3FF, quint32(x));
        }
    const QImage flat = screenImage(codes, 1024, 8, 10, 8, ScreenDither::Ordered);
    ASSERT_EQ(flat.format(), QImage::Format_Grayscale8);
    const auto levels = toScreenLevels(codes, 1024, 8, 10, 8, ScreenDither::Ordered);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 1024; ++x) ASSERT_EQ(flat.constScanLine(y)[x], levels[size_t(y) * 1024 + x]);
    std::vector<std::uint16_t> c8{0, 17, 128, 255};
    for (int bits : {8, 10}) {
        const QImage img = screenImage(c8, 4, 1, 8, bits, ScreenDither::Ordered);
        ASSERT_EQ(img.format(), QImage::Format_Grayscale8);
        for (int x = 0; x < 4; ++x) EXPECT_EQ(img.constScanLine(0)[x], c8[size_t(x)]);
    }
    EXPECT_TRUE(screenImage(codes, 1000, 8, 10, 10, ScreenDither::Ordered).isNull());
    EXPECT_EQ(bitsReachingNote(10, 8), "8 of 10 bits reach this screen");
    EXPECT_EQ(bitsReachingNote(10, 10), "10 of 10 bits reach this screen");
}

TEST(OutputImage, TenBitGreyDdlsOfAMedicalDisplayStayTenBits) {
    const DisplayProfile med = profile("lcd-medical-800");
    PresentOptions o;
    o.jnd_range_map = true;
    const DisplayFrame f = presentFrame(rampImage(), med, o);
    ASSERT_EQ(driveBits(f, med), 10);
    const QImage img = outputImage(f, med, 10);
    ASSERT_EQ(img.format(), QImage::Format_RGB30);
    int above255 = 0;
    for (int x = 0; x < 64; ++x) {
        const quint32 px = reinterpret_cast<const quint32*>(img.constScanLine(1))[x];
        ASSERT_EQ(px & 0x3FF, f.panel_drive[64 + size_t(x)]) << x;
        above255 += f.panel_drive[64 + size_t(x)] > 255;
    }
    EXPECT_GT(above255, 10);  // the ramp uses the upper levels, which 8 bits would not hold
}

// The backlight in its profile's encoding: rg16 for the LED display's 12-bit drive.
TEST(BacklightImage, TwelveBitDriveSplitOverRedAndGreen) {
    const DisplayProfile led = profile("hdr-led-8500");
    const DisplayFrame f = presentFrame(rampImage(), led);
    const QImage bl = backlightImage(f, *led.spec().backlight);
    ASSERT_EQ(bl.width(), f.backlight_cols);
    for (int y = 0; y < f.backlight_rows; ++y)
        for (int x = 0; x < f.backlight_cols; ++x) {
            const QRgb px = bl.pixel(x, y);
            const int v = ((qRed(px) << 8) | qGreen(px)) >> 4;
            ASSERT_EQ(v, f.backlight_drive[size_t(y) * f.backlight_cols + x]) << x << "," << y;
            ASSERT_EQ(qBlue(px), 0);
        }
}

// --show's reading of a drive PNG: sBIT's bits and the high-bit layout; raw drive values without.
TEST(DriveCodesFromPng, SbitHighBitsAndRawValues) {
    PngImage pq;
    pq.width = 3;
    pq.height = 1;
    pq.bit_depth = 16;
    pq.significant_bits = 10;
    pq.samples = {0, 5 << 6, 15 << 6};  // a dark PQ frame: every sample below 2^10
    DriveCodes d = driveCodesFromPng(pq, 0, "pq.png");
    EXPECT_EQ(d.bits, 10);
    EXPECT_EQ(d.codes, (std::vector<std::uint16_t>{0, 5, 15}));
    PngImage panel = pq;
    panel.significant_bits = 0;
    panel.samples = {0, 17, 255};  // panel.png: 8-bit drive values stored as they are
    d = driveCodesFromPng(panel, 8, "panel.png");
    EXPECT_EQ(d.bits, 8);
    EXPECT_EQ(d.codes, (std::vector<std::uint16_t>{0, 17, 255}));
    PngImage inferred = pq;
    inferred.significant_bits = 0;
    inferred.samples = {1 << 6, 700 << 6, 1023 << 6};
    d = driveCodesFromPng(inferred, 0, "x.png");
    EXPECT_EQ(d.bits, 10);  // the low 6 bits unused
    EXPECT_EQ(d.codes, (std::vector<std::uint16_t>{1, 700, 1023}));
    PngImage colour = pq;
    colour.channels = 3;
    colour.samples = {0, 0, 0, 1, 2, 3, 4, 4, 4};
    EXPECT_THROW(driveCodesFromPng(colour, 0, "c.png"), InputError);
}
}  // namespace
