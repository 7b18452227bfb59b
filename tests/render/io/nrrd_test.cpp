// NRRD writer and reader: geometry and values round-trip; bad headers are InputErrors.
#include "core/error.h"
#include "render/io/nrrd.h"

#include <gtest/gtest.h>

#include <limits>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace hdrvr {
namespace {

std::filesystem::path tempFile(const std::string& name) {
    return std::filesystem::temp_directory_path() / ("hdrvr-nrrd-" + std::to_string(::getpid()) + "-" + name);
}

TEST(Nrrd, RoundTripKeepsGeometryAndValues) {
    Volume v;
    v.dims = {3, 2, 2};
    v.spacing_mm = {0.5, 0.75, 2.5};
    v.origin_mm = {-10, 20.25, 300};
    const double cs = std::cos(18.5 * M_PI / 180), sn = std::sin(18.5 * M_PI / 180);
    v.axis = {{{1, 0, 0}, {0, cs, -sn}, {0, sn, cs}}};
    v.hu = {-1024, 0, 1, 2, 3, 4, 5, 6, 7, 8, 3071, -0.5f};
    v.padding = -2000;
    v.modality = "CT";
    const auto p = tempFile("rt.nrrd");
    writeNrrd(p, v);
    const auto r = readNrrd(p);
    std::filesystem::remove(p);
    EXPECT_EQ(r.dims, v.dims);
    EXPECT_EQ(r.hu, v.hu);
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(r.spacing_mm[a], v.spacing_mm[a], 1e-12);  // written with 17 digits
        EXPECT_NEAR(r.origin_mm[a], v.origin_mm[a], 1e-12);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.axis[a][k], v.axis[a][k], 1e-5);  // reader normalises
    }
    EXPECT_EQ(r.padding, v.padding);
    EXPECT_EQ(r.modality, "CT");
    EXPECT_FALSE(r.values_hu);  // not marked HU when written: stays stored units
    v.values_hu = true;
    writeNrrd(p, v);
    EXPECT_TRUE(readNrrd(p).values_hu);  // HU from a CT modality LUT survives `hdrvr import --out`
    std::filesystem::remove(p);
}

TEST(Nrrd, ReadsBigEndianShortWithSpacings) {
    const auto p = tempFile("be.nrrd");
    {
        std::ofstream out(p, std::ios::binary);
        out << "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 1 1\nspacings: 3.2 3.2 1.5\nendian: big\nencoding: raw\n\n";
        const unsigned char data[] = {0x01, 0x02, 0xFF, 0xFE};  // 258, −2
        out.write(reinterpret_cast<const char*>(data), 4);
    }
    const auto v = readNrrd(p);
    std::filesystem::remove(p);
    EXPECT_EQ(v.hu, (std::vector<float>{258, -2}));
    EXPECT_DOUBLE_EQ(v.spacing_mm[2], 1.5);
}

TEST(Nrrd, ReadsVtkHeadsqThroughItsDataFilePattern) {
    // Shared data (MANIFEST.md vol_vtk_headsq): 93 slices quarter.1 … quarter.93, int16 LE, 0..3926.
    const auto v = readNrrd(std::string(HDRVR_SHARED_DATA) + "/vol_vtk_headsq/quarter.nhdr");
    EXPECT_EQ(v.dims, (std::array<int, 3>{64, 64, 93}));
    EXPECT_DOUBLE_EQ(v.spacing_mm[0], 3.2);
    EXPECT_DOUBLE_EQ(v.spacing_mm[2], 1.5);
    EXPECT_EQ(*std::min_element(v.hu.begin(), v.hu.end()), 0.0f);
    EXPECT_EQ(*std::max_element(v.hu.begin(), v.hu.end()), 3926.0f);
}

TEST(Nrrd, BadInputIsAnInputError) {
    const auto p = tempFile("bad.nrrd");
    for (const std::string header : {"P5\n", "NRRD0004\ntype: float\ndimension: 2\nsizes: 2 2\nencoding: raw\n\n",
                                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n",
                                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\nabc",
                                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: x%s%n 1 2 1\n\n",
                                     "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: x%d 5 1 1\n\n"}) {
        std::ofstream(p, std::ios::binary) << header;
        EXPECT_THROW(readNrrd(p), InputError) << header;
    }
    std::filesystem::remove(p);
    Volume v;
    v.dims = {2, 2, 2};
    EXPECT_THROW(writeNrrd(p, v), InputError);  // no voxels
}

// A header that claims more data than the file holds is refused before anything is allocated (1600³
// floats would be a 16 GB allocation), and values no renderer can take (NaN, ±3e38: their gradients
// overflow) are refused with the file and the voxel named.
TEST(Nrrd, ClaimsAreCheckedAgainstTheDataAndValuesAgainstTheirRange) {
    const auto p = tempFile("claims.nrrd");
    {
        std::ofstream f(p, std::ios::binary);
        f << "NRRD0004\ntype: float\ndimension: 3\nsizes: 1600 1600 1600\nencoding: raw\n\n" << std::string(4096, '\0');
    }
    try {
        readNrrd(p);
        FAIL() << "a 16 GB claim with 4 KiB of data was read";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("16384000000 bytes"), std::string::npos) << m;
        EXPECT_NE(m.find("holds 4096 bytes"), std::string::npos) << m;
        EXPECT_NE(m.find(p.string()), std::string::npos) << m;
    }
    for (const float bad : {3e38f, -3e38f, std::numeric_limits<float>::quiet_NaN()}) {
        {
            std::ofstream f(p, std::ios::binary);
            f << "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 1 1\nencoding: raw\nendian: little\n\n";
            const float data[2] = {0.0f, bad};
            f.write(reinterpret_cast<const char*>(data), sizeof data);
        }
        try {
            readNrrd(p);
            FAIL() << "voxel value " << bad << " was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("voxel (1, 0, 0)"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
        }
    }
    std::filesystem::remove(p);
}

}  // namespace
}  // namespace hdrvr
