// The orientation matrix: the head phantom written as DICOM series stacked, flipped, acquired in other
// planes, oblique and feet-first, read back through the importer, and checked in the three reformatted
// planes (labels and where a known structure lands on screen) and in the 3D view's first frame.
// The phantom's teeth are inferior and anterior; a dense bead marks the patient's left (the head
// itself is left–right symmetric, so without it a left–right swap would pass unseen).
#include "dicom/head_phantom.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/mpr.h"
#include "render/io/raw_volume.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <unistd.h>

namespace hdrvr {
namespace {

namespace fs = std::filesystem;

const Vec3 kTooth{0, -63, -69};  // on the upper dental arch (headPhantomHu): anterior, inferior, midline
const Vec3 kBead{40, 0, 30};     // HeadPhantomSpec::left_marker: the patient's left

struct Case {
    const char* name;
    dicom::HeadPhantomSpec spec;
};

dicom::HeadPhantomSpec base() {
    dicom::HeadPhantomSpec s;
    s.columns = 100, s.rows = 100, s.slices = 40;  // 200 × 200 × 160 mm: the teeth (z > −76 mm) are in
    s.pixel_mm = 2, s.slice_mm = 4;
    s.left_marker = true;
    s.patient_position = "HFS";
    return s;
}

std::vector<Case> cases() {
    std::vector<Case> out;
    auto add = [&](const char* name, auto&& edit) {
        dicom::HeadPhantomSpec s = base();
        edit(s);
        out.push_back({name, s});
    };
    add("axial_inferior_to_superior", [](auto&) {});
    add("axial_superior_to_inferior", [](auto& s) { s.reverse_stack = true; });
    add("rows_flipped", [](auto& s) { s.orientation = {-1, 0, 0, 0, 1, 0}; });
    add("columns_flipped", [](auto& s) { s.orientation = {1, 0, 0, 0, -1, 0}; });
    add("acquired_coronal", [](auto& s) {
        s.orientation = {1, 0, 0, 0, 0, -1};
        s.columns = 100, s.rows = 80, s.slices = 50;
        s.pixel_mm = 2, s.slice_mm = 4;
    });
    add("acquired_sagittal", [](auto& s) {
        s.orientation = {0, 1, 0, 0, 0, -1};
        s.columns = 100, s.rows = 80, s.slices = 50;
    });
    add("oblique_20deg_two_axes", [](auto& s) {
        // Rz(20°)·Rx(20°): the row and column directions of a plane tilted about two axes.
        const double a = 20 * std::numbers::pi / 180, c = std::cos(a), sn = std::sin(a);
        s.orientation = {c, sn, 0, -sn * c, c * c, sn};
        s.columns = 120, s.rows = 120, s.slices = 50;
    });
    add("feet_first", [](auto& s) {
        // Feet first supine: the scanner's rows run from the patient's left to right and the table
        // moves the other way; the geometry in the file is still patient space.
        s.patient_position = "FFS";
        s.orientation = {-1, 0, 0, 0, 1, 0};
        s.reverse_stack = true;
    });
    return out;
}

Volume writeAndLoad(const dicom::HeadPhantomSpec& spec) {
    static std::atomic<int> n{0};
    const fs::path dir = fs::temp_directory_path() / ("hdrvr-mpr-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    struct Cleanup {
        fs::path p;
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(p, ec);
        }
    } cleanup{dir};
    dicom::writeHeadPhantom(dir, spec);
    const auto scan = dicom::scanSeries(dir);
    EXPECT_EQ(scan.series.size(), 1u);
    return dicom::loadSeries(scan.series.at(0)).volume;
}

struct Blob {
    double right_mm = 0, down_mm = 0;  // centroid from the image centre, along the image's +x and +y (down)
    int pixels = 0;
};

// Centroid of the pixels above `hu` (teeth 2800 HU, bead 3000 HU; bone elsewhere is ≤ 1500 HU), in mm
// from the image centre as the viewer sees it.
Blob blob(const SliceImage& s, float hu) {
    Blob b;
    double sx = 0, sy = 0;
    const SliceGeometry& g = s.geometry;
    for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
            const size_t k = size_t(y) * g.width + x;
            if (s.inside[k] && s.values[k] > hu) sx += x + 0.5, sy += y + 0.5, ++b.pixels;
        }
    if (b.pixels) {
        b.right_mm = (sx / b.pixels - 0.5 * g.width) * g.pixel_mm;
        b.down_mm = (sy / b.pixels - 0.5 * g.height) * g.pixel_mm;
    }
    return b;
}

std::string labels(const SliceGeometry& g) {
    return g.labels.top + "/" + g.labels.bottom + "/" + g.labels.left + "/" + g.labels.right;
}

class OrientationMatrix : public ::testing::TestWithParam<Case> {};

TEST_P(OrientationMatrix, LabelsAndKnownStructuresInEveryView) {
    const Case& c = GetParam();
    const Volume v = writeAndLoad(c.spec);
    const SliceImage axT = resampleSlice(v, sliceGeometry(v, SlicePlane::Axial, kTooth));
    const SliceImage coT = resampleSlice(v, sliceGeometry(v, SlicePlane::Coronal, kTooth));
    const SliceImage saT = resampleSlice(v, sliceGeometry(v, SlicePlane::Sagittal, kTooth));
    EXPECT_EQ(labels(axT.geometry), "A/P/R/L");
    EXPECT_EQ(labels(coT.geometry), "S/I/R/L");
    EXPECT_EQ(labels(saT.geometry), "S/I/A/P");

    // Teeth (2800 HU; 2000 HU leaves out the skull and sinus walls): 55…66 mm anterior and 62…76 mm
    // inferior of the centre, on the midline. The bounds leave 10 mm for partial volume.
    const Blob ta = blob(axT, 2000), tc = blob(coT, 2000), ts = blob(saT, 2000);
    ASSERT_GT(ta.pixels, 20) << c.name;
    ASSERT_GT(tc.pixels, 5) << c.name;
    ASSERT_GT(ts.pixels, 5) << c.name;
    EXPECT_LT(ta.down_mm, -40) << c.name << ": axial, the teeth are anterior: up";
    EXPECT_NEAR(ta.right_mm, 0, 6) << c.name << ": axial, the teeth are on the midline";
    EXPECT_GT(tc.down_mm, 55) << c.name << ": coronal, the teeth are inferior: down";
    EXPECT_NEAR(tc.right_mm, 0, 6) << c.name;
    EXPECT_LT(ts.right_mm, -40) << c.name << ": sagittal, the teeth are anterior: on the left";
    EXPECT_GT(ts.down_mm, 55) << c.name << ": sagittal, the teeth are inferior: down";

    // The bead (3000 HU): 40 mm to the patient's left of the midline, 30 mm superior of the centre.
    const SliceImage axB = resampleSlice(v, sliceGeometry(v, SlicePlane::Axial, kBead));
    const SliceImage coB = resampleSlice(v, sliceGeometry(v, SlicePlane::Coronal, kBead));
    const SliceImage saB = resampleSlice(v, sliceGeometry(v, SlicePlane::Sagittal, kBead));
    const Blob ba = blob(axB, 2900), bc = blob(coB, 2900), bs = blob(saB, 2900);
    ASSERT_GT(ba.pixels, 5) << c.name;
    ASSERT_GT(bc.pixels, 5) << c.name;
    ASSERT_GT(bs.pixels, 5) << c.name;
    EXPECT_NEAR(ba.right_mm, 40, 4) << c.name << ": axial, the patient's left is on the viewer's right";
    EXPECT_NEAR(ba.down_mm, 0, 4) << c.name;
    EXPECT_NEAR(bc.right_mm, 40, 4) << c.name << ": coronal, the patient's left is on the viewer's right";
    EXPECT_NEAR(bc.down_mm, -30, 4) << c.name << ": coronal, the bead is superior: up";
    EXPECT_NEAR(bs.right_mm, 0, 4) << c.name << ": sagittal, the bead is neither anterior nor posterior";
    EXPECT_NEAR(bs.down_mm, -30, 4) << c.name;
    // The image centre is where the report says, in patient space.
    EXPECT_NEAR(axB.geometry.centre_lps[2], kBead[2], 1e-9);

    // The 3D view's first frame: the CPU renderer at azimuth 0, elevation 0 (the anterior view,
    // facing the patient). Max-value projection: the bead outshines everything (3000 HU), the teeth
    // (2800 HU) everything but the bead.
    auto vp = std::make_shared<Volume>(v);
    DerivedFields fields(vp);
    const auto profile = test::profile();
    const RenderTables t = bind(linearRamp(fields, Operand::Value, profile), profile, Operator::MaxValue, fields);
    Camera cam;
    cam.width = cam.height = 96;
    RenderSettings rs;
    rs.step_voxels = 0.5;
    CpuRaycaster rc;
    const RenderResult r = rc.render(fields, t, cam, rs);
    int beadLeft = 0, beadRight = 0, beadTop = 0, beadBottom = 0, teethTop = 0, teethBottom = 0, teethOff = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const float m = r.projected.at(x, y);
            if (m > 2900) (x < cam.width / 2 ? beadLeft : beadRight)++, (y < cam.height / 2 ? beadTop : beadBottom)++;
            if (m > 2700 && m <= 2850) {
                (y < cam.height / 2 ? teethTop : teethBottom)++;
                teethOff += std::abs(x + 0.5 - cam.width / 2.0) > cam.width * 0.25;
            }
        }
    EXPECT_GT(beadRight, 5) << c.name << ": 3D anterior view, the patient's left is on the viewer's right";
    EXPECT_EQ(beadLeft, 0) << c.name;
    EXPECT_EQ(beadBottom, 0) << c.name << ": 3D, the bead is superior (up)";
    EXPECT_GT(teethBottom, 20) << c.name << ": 3D, the teeth are inferior (down)";
    EXPECT_LT(teethTop, teethBottom / 10 + 1) << c.name;
    EXPECT_LT(teethOff, teethBottom / 10 + 1) << c.name << ": 3D, the teeth are on the midline";
}

INSTANTIATE_TEST_SUITE_P(Phantom, OrientationMatrix, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(OrientationMatrix, StackOrderGivesIdenticalImages) {
    dicom::HeadPhantomSpec up = base(), down = base();
    down.reverse_stack = true;
    const Volume a = writeAndLoad(up), b = writeAndLoad(down);
    for (const SlicePlane p : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal})
        for (const Vec3& at : {kTooth, kBead, Vec3{0, 0, 0}}) {
            const SliceWindow w{400, 40};
            EXPECT_EQ(windowSlice(resampleSlice(a, sliceGeometry(a, p, at)), w),
                      windowSlice(resampleSlice(b, sliceGeometry(b, p, at)), w))
                << toString(p);
        }
}

// The shared real heads keep their orientation. Each skips when the data is absent.
fs::path shared(const char* name) { return fs::path(HDRVR_SHARED_DATA) / name; }

Volume loadLargestCt(const fs::path& dir) {
    const auto scan = dicom::scanSeries(dir);
    const dicom::SeriesInfo* pick = nullptr;
    for (const auto& s : scan.series)
        if (s.modality == "CT" && s.kind == "volume" && (!pick || s.slices > pick->slices)) pick = &s;
    if (!pick) throw Error("no CT volume series in " + dir.string());
    return dicom::loadSeries(*pick).volume;
}

// Tissue (above `threshold`) per image row, as a fraction of the rows's inside pixels.
std::vector<double> rowTissue(const SliceImage& s, float threshold) {
    std::vector<double> out(size_t(s.geometry.height), 0);
    for (int y = 0; y < s.geometry.height; ++y) {
        int in = 0, t = 0;
        for (int x = 0; x < s.geometry.width; ++x) {
            const size_t k = size_t(y) * s.geometry.width + x;
            in += s.inside[k];
            t += s.inside[k] && s.values[k] > threshold;
        }
        out[size_t(y)] = in ? double(t) / in : 0;
    }
    return out;
}

TEST(RealHeads, StanfordHeadStackedDownwardsIsShownSuperiorUp) {
    const fs::path dir = shared("vol_stanford_cthead");
    if (!fs::exists(dir / "CThead.1")) GTEST_SKIP() << "shared data absent: " << dir;
    const Volume v = readStanfordCtHead(dir);
    ASSERT_LT(v.axis[2][2], 0) << "the reader stores k = −z";
    EXPECT_FALSE(v.values_hu) << "Stanford values are stored units, not HU";
    // Slice 1 (k = 0) is the top of the head, above the vertex: the first rows of the coronal and
    // sagittal images hold air, the bottom rows the neck (tissue). Stored units: air ≈ 0, tissue > 600.
    for (const SlicePlane p : {SlicePlane::Coronal, SlicePlane::Sagittal}) {
        const SliceImage s = resampleSlice(v, sliceGeometry(v, p, volumeCentre(v)));
        const auto rows = rowTissue(s, 600);
        const size_t n = rows.size();
        double top = 0, bottom = 0;
        for (size_t y = 0; y < n / 20; ++y) top += rows[y] / double(n / 20);
        for (size_t y = n - n / 5; y < n; ++y) bottom += rows[y] / double(n / 5);
        EXPECT_LT(top, bottom) << toString(p) << ": the head's top (vertex) must be up";
        EXPECT_EQ(sliceGeometry(v, p, {0, 0, 0}).labels.top, "S");
    }
}

// GE (gantry tilt, uneven spacing) and Philips series 201 are upright axial heads (rows anterior →
// posterior, columns the patient's right → left).
void checkUprightAxialSeries(const fs::path& dir) {
    if (!fs::exists(dir)) GTEST_SKIP() << "shared data absent: " << dir;
    const Volume v = loadLargestCt(dir);
    EXPECT_TRUE(v.values_hu);
    // The central axial plane from the reformatting equals the nearest stored slice in voxel order
    // (rows anterior → posterior, columns right → left) wherever it samples a voxel centre.
    const SliceGeometry g = sliceGeometry(v, SlicePlane::Axial, volumeCentre(v));
    EXPECT_EQ(labels(g), "A/P/R/L");
    const SliceImage s = resampleSlice(v, g);
    ASSERT_GT(v.axis[0][0], 0.99) << "rows run towards the patient's left";
    // Every sampled pixel holds a value between those of the 8 stored voxels around its patient
    // position: the plane is resampled in patient space (for the tilted GE stack the axial plane
    // crosses the stored slices; voxel order would put other voxels there).
    int compared = 0, within = 0;
    for (int y = 3; y < g.height; y += 29)
        for (int x = 3; x < g.width; x += 31) {
            const size_t k = size_t(y) * g.width + x;
            if (!s.inside[k]) continue;
            const Vec3 q = g.patientPoint(x + 0.5, y + 0.5);
            std::array<int, 3> i0{};
            for (int a = 0; a < 3; ++a) {
                double u = 0;
                for (int c = 0; c < 3; ++c) u += (q[c] - v.origin_mm[c]) * v.axis[a][c];
                i0[a] = std::clamp(int(std::floor(u / v.spacing_mm[a])), 0, v.dims[a] - 1);
            }
            float lo = v.at(i0[0], i0[1], i0[2]), hi = lo;
            for (int n = 0; n < 8; ++n) {
                const float w = v.at(std::min(i0[0] + (n & 1), v.dims[0] - 1), std::min(i0[1] + (n >> 1 & 1), v.dims[1] - 1),
                                     std::min(i0[2] + (n >> 2 & 1), v.dims[2] - 1));
                lo = std::min(lo, w), hi = std::max(hi, w);
            }
            ++compared;
            within += s.values[k] >= lo - 0.01f && s.values[k] <= hi + 0.01f;
        }
    ASSERT_GT(compared, 50);
    EXPECT_EQ(within, compared);
}

TEST(RealHeads, GeTiltedHeadKeepsItsOrientation) { checkUprightAxialSeries(shared("ct_head_ge_tilt_varspacing")); }
TEST(RealHeads, PhilipsHeadKeepsItsOrientation) { checkUprightAxialSeries(shared("ct_head_philips_mixed_series")); }

}  // namespace
}  // namespace hdrvr
