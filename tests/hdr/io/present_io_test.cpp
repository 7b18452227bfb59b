// What leaves hdrvr for a display carries its meaning: the PQ PNG's cICP, mDCv and cLLi chunks
// (parsed back, CRCs checked), sBIT, luminance EXR headers, and the backlight drive image in the
// encoding its profile names, bit for bit.
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "hdr/perception/pq.h"
#include "hdr/display/present.h"
#include "hdr/io/present_io.h"
#include "hdr/io/profile_json.h"
#include "hdr/display/screen_levels.h"
#include "hdr/display/test_images.h"

#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <unistd.h>

using namespace hdrvr;
namespace fs = std::filesystem;

namespace {
DisplayProfile builtin(const std::string& name) {
    return ProfileLibrary({fs::path(HDRVR_SOURCE_RESOURCES) / "displays"}).load(name);
}

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("hdrvr_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::uint32_t be32(const std::vector<std::uint8_t>& d, size_t at) {
    return (std::uint32_t(d[at]) << 24) | (std::uint32_t(d[at + 1]) << 16) | (std::uint32_t(d[at + 2]) << 8) | d[at + 3];
}
std::uint32_t be16(const std::vector<std::uint8_t>& d, size_t at) { return (std::uint32_t(d[at]) << 8) | d[at + 1]; }

const PngChunk* find(const std::vector<PngChunk>& chunks, const std::string& type) {
    for (const auto& c : chunks)
        if (c.type == type) return &c;
    return nullptr;
}
size_t indexOf(const std::vector<PngChunk>& chunks, const std::string& type) {
    for (size_t i = 0; i < chunks.size(); ++i)
        if (chunks[i].type == type) return i;
    return chunks.size();
}

// A PQ profile of the built-in one with narrow range, to see the flag follow the profile.
DisplayProfile narrowPq() {
    auto s = builtin("hdr10-pq-1000").spec();
    s.pq.narrow_range = true;
    return DisplayProfile(s);
}
}  // namespace

TEST(DisplayOutput, PqPngCarriesCicpMdcvAndClliBeforeIdat) {
    for (const bool narrow : {false, true}) {
        const DisplayProfile p = narrow ? narrowPq() : builtin("hdr10-pq-1000");
        const DisplayFrame f = presentFrame(syntheticTestImage("default", 96, 64), p);
        const fs::path dir = tempDir(narrow ? "pqpng_narrow" : "pqpng");
        writeDisplayFrame(f, p, dir);
        const auto chunks = readPngChunks(dir / "pq.png");
        ASSERT_FALSE(chunks.empty());
        EXPECT_EQ(chunks.front().type, "IHDR");
        EXPECT_EQ(chunks.back().type, "IEND");
        const size_t idat = indexOf(chunks, "IDAT");
        for (const char* t : {"cICP", "mDCv", "cLLi", "sBIT"}) EXPECT_LT(indexOf(chunks, t), idat) << t << " must come before IDAT";

        const PngChunk* cicp = find(chunks, "cICP");
        ASSERT_TRUE(cicp);
        ASSERT_EQ(cicp->data.size(), 4u);
        EXPECT_EQ(cicp->data[0], 9);   // BT.2020 primaries
        EXPECT_EQ(cicp->data[1], 16);  // SMPTE ST 2084
        EXPECT_EQ(cicp->data[2], 0);   // identity matrix: RGB / grey
        EXPECT_EQ(cicp->data[3], narrow ? 0 : 1);

        const PngChunk* mdcv = find(chunks, "mDCv");
        ASSERT_TRUE(mdcv);
        ASSERT_EQ(mdcv->data.size(), 24u);
        // Red, green, blue, white in units of 0.00002: BT.2020 and D65.
        const double xy[8] = {0.708, 0.292, 0.170, 0.797, 0.131, 0.046, 0.3127, 0.3290};
        for (int i = 0; i < 8; ++i) EXPECT_EQ(be16(mdcv->data, size_t(2 * i)), std::lround(xy[i] / 0.00002)) << i;
        EXPECT_EQ(be32(mdcv->data, 16), 1000u * 10000u);  // peak 1000 cd/m² in 0.0001 cd/m²
        EXPECT_EQ(be32(mdcv->data, 20), 50u);             // black 0.005 cd/m²

        // cLLi from the frame's own codes, computed here from the EOTF directly.
        double maxCll = 0, sum = 0;
        for (auto c : f.panel_drive) {
            const double L = pqDecode(pqSignalFromCode(c, 10, narrow)).cd_m2;
            maxCll = std::max(maxCll, L);
            sum += L;
        }
        const PngChunk* clli = find(chunks, "cLLi");
        ASSERT_TRUE(clli);
        ASSERT_EQ(clli->data.size(), 8u);
        EXPECT_EQ(be32(clli->data, 0), std::lround(maxCll / 0.0001));
        EXPECT_EQ(be32(clli->data, 4), std::lround(sum / double(f.panel_drive.size()) / 0.0001));
        EXPECT_GT(maxCll, 10.0);  // the test image is not black

        // The samples still hold the codes in their high bits, sBIT names the 10.
        const PngImage png = readPng(dir / "pq.png");
        EXPECT_EQ(png.bit_depth, 16);
        EXPECT_EQ(png.significant_bits, 10);
        ASSERT_EQ(png.samples.size(), f.panel_drive.size());
        for (size_t i = 0; i < png.samples.size(); ++i) ASSERT_EQ(png.samples[i], f.panel_drive[i] << 6) << i;
        fs::remove_all(dir);
    }
}

TEST(DisplayOutput, ADamagedChunkIsRefusedNamingIt) {
    const fs::path dir = tempDir("pngcrc");
    writePng16(dir / "a.png", 4, 2, 1, std::vector<std::uint16_t>(8, 4096), {10, {pngClliChunk(100, 50)}});
    ASSERT_NE(find(readPngChunks(dir / "a.png"), "cLLi"), nullptr);
    // Flip one bit of cLLi's data: its CRC no longer matches.
    std::string bytes;
    {
        std::ifstream in(dir / "a.png", std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const size_t at = bytes.find("cLLi");
    ASSERT_NE(at, std::string::npos);
    bytes[at + 5] = char(bytes[at + 5] ^ 1);
    std::ofstream(dir / "b.png", std::ios::binary) << bytes;
    try {
        readPngChunks(dir / "b.png");
        FAIL() << "a wrong CRC was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("cLLi"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("b.png"), std::string::npos) << e.what();
    }
    EXPECT_THROW(writePng16(dir / "c.png", 1, 1, 1, {0}, {0, {{"IDAT", {1}}}}), Error);  // critical type refused
    fs::remove_all(dir);
}

TEST(DisplayOutput, LuminanceExrStatesItsWhiteLuminanceAndChromaticities) {
    const fs::path dir = tempDir("exrhdr");
    writeExr(dir / "luminance.exr", Image(8, 4, 1, 120.f));
    Imf::InputFile in((dir / "luminance.exr").string().c_str());
    ASSERT_TRUE(Imf::hasWhiteLuminance(in.header()));
    EXPECT_EQ(Imf::whiteLuminance(in.header()), 1.0f);  // one unit is one cd/m²
    ASSERT_TRUE(Imf::hasChromaticities(in.header()));
    const Imf::Chromaticities c = Imf::chromaticities(in.header());
    EXPECT_NEAR(c.white.x, 0.3127, 1e-4);
    EXPECT_NEAR(c.white.y, 0.3290, 1e-4);
    EXPECT_NEAR(c.red.x, 0.64, 1e-4);
    EXPECT_EQ(readExr(dir / "luminance.exr").luminance.data.front(), 120.f);
    fs::remove_all(dir);
}

TEST(BacklightEncoding, EveryEncodingGivesBackEveryDriveValue) {
    for (auto e : {BacklightEncoding::Grey8, BacklightEncoding::Grey10, BacklightEncoding::Rg16})
        for (int bits = 1; bits <= capacityBits(e); ++bits) {
            const int n = 1 << bits;
            std::vector<std::uint16_t> drive(static_cast<size_t>(n));
            for (int v = 0; v < n; ++v) drive[size_t(v)] = std::uint16_t(v);
            const EncodedDrive img = encodeBacklight(drive, n, 1, bits, e);
            ASSERT_EQ(img.samples.size(), drive.size() * size_t(img.channels));
            for (auto s : img.samples) ASSERT_LT(s, 1u << img.bits) << toString(e);
            ASSERT_EQ(decodeBacklight(img, bits, e), drive) << toString(e) << " at " << bits << " bits";
        }
    // rg16 of a 12-bit drive: the 12 bits left-aligned, high byte red, low byte green, blue 0.
    const EncodedDrive rg = encodeBacklight({0xABC}, 1, 1, 12, BacklightEncoding::Rg16);
    EXPECT_EQ(rg.samples, (std::vector<std::uint16_t>{0xAB, 0xC0, 0}));
    EXPECT_THROW(encodeBacklight({1}, 1, 1, 12, BacklightEncoding::Grey10), InputError);
}

TEST(BacklightEncoding, ProfilesNameTheirsAndRefuseOneTooNarrow) {
    EXPECT_EQ(builtin("hdr-led-8500").spec().backlight->encoding, BacklightEncoding::Rg16);
    EXPECT_EQ(builtin("hdr-projector-2700").spec().backlight->encoding, BacklightEncoding::Grey8);
    const std::string base = R"({"name":"t","kind":"dual-modulation","peak_cd_m2":3000,"black_cd_m2":0.05,
        "panel":{"response":"gamma","bits":8},"backlight":{"type":"led","resolution":[4,4],"psf":{"sigma":1.0},"drive_bits":12)";
    EXPECT_EQ(parseDisplayProfile(base + "}}", "t.json").spec().backlight->encoding, BacklightEncoding::Rg16);  // default
    try {
        parseDisplayProfile(base + R"(,"encoding":"grey8"}})", "t.json");
        FAIL() << "grey8 accepted for 12 drive bits";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("backlight.encoding grey8 holds 8 bits"), std::string::npos) << e.what();
    }
    try {
        parseDisplayProfile(base + R"(,"encoding":"rgb565"}})", "t.json");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("'rgb565' is not one of: grey8, grey10, rg16"), std::string::npos) << e.what();
    }
    // It survives the JSON round trip.
    const auto p = parseDisplayProfile(base + R"(,"encoding":"rg16"}})", "t.json");
    EXPECT_EQ(parseDisplayProfile(displayProfileToJson(p), "rt").spec().backlight->encoding, BacklightEncoding::Rg16);
}
