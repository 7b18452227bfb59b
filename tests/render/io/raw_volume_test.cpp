// Raw classic volumes: spec parsing, the real tooth / engine (gzip) / Stanford CT head from
// ../shared/data, and refused inputs.
#include "render/io/raw_volume.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

namespace hdrvr {
namespace {

namespace fs = std::filesystem;
const fs::path kData = HDRVR_SHARED_DATA;

TEST(RawVolume, ParsesSpecsWithAndWithoutSpacing) {
    const auto a = parseRawVolumeSpec("/x/tooth.raw:103x94x161:uint8");
    EXPECT_EQ(a.file, fs::path("/x/tooth.raw"));
    EXPECT_EQ(a.dims, (std::array<int, 3>{103, 94, 161}));
    EXPECT_EQ(a.type, RawSampleType::U8);
    const auto b = parseRawVolumeSpec("c:/d/e.raw:4x5x6:int16be:0.4x0.4x5");
    EXPECT_EQ(b.file, fs::path("c:/d/e.raw"));
    EXPECT_EQ(b.type, RawSampleType::I16BE);
    EXPECT_DOUBLE_EQ(b.spacing_mm[2], 5.0);
    for (const char* bad : {"f.raw", "f.raw:4x5:uint8", "f.raw:4x5x6:uint9", "f.raw:0x5x6:uint8", "f.raw:4x5x6:uint8:1x0x1",
                            "f.raw:4.5x5x6:uint8"})
        EXPECT_THROW(parseRawVolumeSpec(bad), InputError) << bad;
}

TEST(RawVolume, ReadsEveryTypeAndRefusesAWrongSize) {
    const fs::path dir = fs::temp_directory_path() / "hdrvr_raw_volume_test";
    fs::create_directories(dir);
    {
        std::ofstream(dir / "a.raw", std::ios::binary).write("\x01\x02\xff\xfe", 4);
    }
    RawVolumeSpec s;
    s.file = dir / "a.raw";
    s.dims = {2, 1, 1};
    struct Row { RawSampleType t; float v0, v1; } rows[] = {
        {RawSampleType::U16LE, 513, 65279}, {RawSampleType::U16BE, 258, 65534},
        {RawSampleType::I16LE, 513, -257},  {RawSampleType::I16BE, 258, -2}};
    for (const auto& r : rows) {
        s.type = r.t;
        const Volume v = readRawVolume(s);
        EXPECT_EQ(v.hu[0], r.v0);
        EXPECT_EQ(v.hu[1], r.v1);
    }
    s.type = RawSampleType::U8;
    EXPECT_THROW(readRawVolume(s), InputError);  // 4 bytes for 2 samples
    s.file = dir / "missing.raw";
    EXPECT_THROW(readRawVolume(s), InputError);
    fs::remove_all(dir);
}

TEST(RawVolume, ReadsTheToothAndTheGzippedEngine) {
    if (!fs::exists(kData / "vol_tooth")) GTEST_SKIP() << "shared data not found at " << kData;
    const Volume tooth = readRawVolume(parseRawVolumeSpec((kData / "vol_tooth/tooth_103x94x161_uint8.raw").string() +
                                                          ":103x94x161:uint8"));
    EXPECT_EQ(tooth.voxelCount(), 103u * 94 * 161);
    EXPECT_GT(*std::max_element(tooth.hu.begin(), tooth.hu.end()), 100.0f);
    const Volume engine = readRawVolume(parseRawVolumeSpec((kData / "vol_engine/engine_256x256x128_uint8.raw.gz").string() +
                                                           ":256x256x128:uint8"));
    EXPECT_EQ(engine.voxelCount(), 256u * 256 * 128);
    EXPECT_EQ(*std::max_element(engine.hu.begin(), engine.hu.end()), 255.0f);
}

TEST(RawVolume, ReadsTheStanfordCtHead) {
    const fs::path head = kData / "vol_stanford_cthead";
    if (!fs::exists(head)) GTEST_SKIP() << "shared data not found at " << head;
    ASSERT_TRUE(isStanfordCtHeadFolder(head));
    const Volume v = readStanfordCtHead(head);
    EXPECT_EQ(v.dims, (std::array<int, 3>{256, 256, 113}));
    EXPECT_DOUBLE_EQ(v.spacing_mm[2], 2.0);
    EXPECT_EQ(v.axis[2][2], -1.0);  // slice 1 at the top
    const auto [lo, hi] = std::minmax_element(v.hu.begin(), v.hu.end());
    EXPECT_EQ(*lo, 0.0f);
    EXPECT_EQ(*hi, 3272.0f);  // MANIFEST: values 0..3272
    EXPECT_FALSE(isStanfordCtHeadFolder(kData / "vol_tooth"));
    EXPECT_THROW(readStanfordCtHead(kData / "vol_tooth"), InputError);
}

}  // namespace
}  // namespace hdrvr
