// Derived fields: gradient magnitude in mm (anisotropic spacing, borders, padding), lazy caching,
// histograms without padding, macro cells that bound trilinear samples.
#include "render/derived_fields.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrvr {
namespace {

std::shared_ptr<Volume> linearRamp(int nx, int ny, int nz, std::array<double, 3> sp, std::array<double, 3> slope) {
    auto v = test::constantVolume(nx, ny, nz, 0, sp);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                v->hu[v->index(i, j, k)] =
                    static_cast<float>(slope[0] * i * sp[0] + slope[1] * j * sp[1] + slope[2] * k * sp[2]);
    return v;
}

TEST(DerivedFields, GradientOfALinearFieldIsExactEverywhereIncludingBorders) {
    // f = 3x + 4y + 12z (HU, x/y/z in mm): |∇f| = 13 HU/mm at every voxel; one-sided differences at the
    // border are exact for a linear field, so borders must match too (tolerance 1e-4 HU/mm, float).
    for (auto sp : {std::array<double, 3>{1, 1, 1}, std::array<double, 3>{0.4, 0.4, 5.0}}) {
        const auto v = linearRamp(5, 4, 3, sp, {3, 4, 12});
        const Field g = gradientMagnitude(*v);
        for (size_t i = 0; i < g.data.size(); ++i) EXPECT_NEAR(g.data[i], 13.0, 1e-4) << "voxel " << i << " spacing z " << sp[2];
    }
}

TEST(DerivedFields, GradientAtTheBorderIsOneSided) {
    // f = x² along a 4-voxel row (1 mm): central (f(i+1) − f(i−1))/2 inside, one-sided at the ends.
    auto v = test::constantVolume(4, 1, 1, 0);
    for (int i = 0; i < 4; ++i) v->hu[i] = float(i * i);
    const Field g = gradientMagnitude(*v);
    const float expected[4] = {1, 2, 4, 5};  // (1−0), (4−0)/2, (9−1)/2, (9−4)
    for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(g.data[i], expected[i]) << i;
}

TEST(DerivedFields, OneVoxelAndOneSliceVolumesHaveFiniteGradients) {
    const auto one = test::constantVolume(1, 1, 1, 42);
    DerivedFields f1(one);
    EXPECT_EQ(f1.field(Operand::Gradient).data[0], 0.0f);
    EXPECT_EQ(f1.field(Operand::Product).data[0], 0.0f);
    auto slice = linearRamp(6, 5, 1, {0.4, 0.4, 5.0}, {1, 0, 0});
    DerivedFields f2(slice);
    for (float g : f2.field(Operand::Gradient).data) EXPECT_NEAR(g, 1.0, 1e-5);
}

TEST(DerivedFields, PaddingIsLeftOutOfGradientsRangesAndHistograms) {
    auto v = test::constantVolume(6, 1, 1, 0);
    const float vals[6] = {-2000, 10, 20, 30, 40, -2000};
    for (int i = 0; i < 6; ++i) v->hu[i] = vals[i];
    v->padding = -2000.0f;
    DerivedFields f(v);
    const Field& val = f.field(Operand::Value);
    EXPECT_EQ(val.min, 10.0);
    EXPECT_EQ(val.max, 40.0);
    EXPECT_EQ(val.data[0], 10.0f);  // padding holds the lowest non-padding value
    const Field& g = f.field(Operand::Gradient);
    EXPECT_EQ(g.data[0], 0.0f);
    EXPECT_FLOAT_EQ(g.data[1], 10.0f);  // one-sided: the padding neighbour is not used
    EXPECT_FLOAT_EQ(g.data[4], 10.0f);
    const Histogram h = f.histogram(Operand::Value, 4);
    EXPECT_EQ(h.total, 4u);
    EXPECT_TRUE(f.isPaddingAt(0.2, 0, 0));
    EXPECT_FALSE(f.isPaddingAt(0.6, 0, 0));
    EXPECT_EQ(f.nonPaddingCount(), 4u);
}

TEST(DerivedFields, AllPaddingVolumeIsEmptyNotAnError) {
    auto v = test::constantVolume(3, 3, 3, -1024);
    v->padding = -1024.0f;
    DerivedFields f(v);
    EXPECT_EQ(f.histogram(Operand::Value).total, 0u);
    EXPECT_EQ(f.field(Operand::Value).min, 0.0);
}

TEST(DerivedFields, FieldsAreComputedOnlyWhenAskedAndCached) {
    DerivedFields f(test::constantVolume(4, 4, 4, 1));
    EXPECT_FALSE(f.computed(Operand::Gradient));
    const Field& a = f.field(Operand::Value);
    EXPECT_FALSE(f.computed(Operand::Gradient));
    const Field& g1 = f.field(Operand::Gradient);
    const Field& g2 = f.field(Operand::Gradient);
    EXPECT_EQ(&g1, &g2);
    EXPECT_EQ(&a, &f.field(Operand::Value));
}

TEST(DerivedFields, ProductIsShiftedValueTimesGradient) {
    const auto v = linearRamp(4, 1, 1, {2, 1, 1}, {1, 0, 0});  // values 0, 2, 4, 6; gradient 1/mm
    v->hu[0] = -100;                                             // min value −100
    DerivedFields f(v);
    const Field& p = f.field(Operand::Product);
    const Field& g = f.field(Operand::Gradient);
    for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(p.data[i], float((v->hu[i] + 100.0) * g.data[i]));
    EXPECT_GE(p.min, 0.0);
}

TEST(DerivedFields, MacroCellsBoundTheirVoxelsWithAOneVoxelMargin) {
    auto v = test::constantVolume(20, 9, 3, 0);
    v->hu[v->index(8, 4, 1)] = 50;  // in cell 1 along x, on cell 0's margin (cells of 8)
    DerivedFields f(v);
    const MacroCells& mc = f.macroCells(Operand::Value);
    EXPECT_EQ(mc.cells[0], 3);
    EXPECT_EQ(mc.max[mc.index(0, 0, 0)], 50.0f);
    EXPECT_EQ(mc.max[mc.index(1, 0, 0)], 50.0f);
    EXPECT_EQ(mc.max[mc.index(2, 0, 0)], 0.0f);
}

TEST(DerivedFields, BadVolumesAreRefusedWithAMessage) {
    auto v = test::constantVolume(2, 2, 2, 0);
    v->spacing_mm[2] = 0;
    try {
        DerivedFields f(v);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("spacing along axis 2"), std::string::npos) << e.what();
    }
    auto w = test::constantVolume(2, 2, 2, 0);
    w->hu[3] = std::nanf("");
    EXPECT_THROW(DerivedFields{w}, InputError);
    auto u = test::constantVolume(2, 2, 2, 0);
    u->hu.pop_back();
    EXPECT_THROW(DerivedFields{u}, InputError);
}

}  // namespace
}  // namespace hdrvr

namespace hdrvr {
namespace {

TEST(DerivedFields, TheValueFieldIsAViewUnlessPaddingMustBeReplaced) {
    // Memory: rendering the value costs no copy of the volume; only padding forces one.
    auto v = test::constantVolume(4, 4, 4, 3);
    DerivedFields f(v);
    EXPECT_EQ(f.field(Operand::Value).data.data(), v->hu.data());
    EXPECT_EQ(f.field(Operand::Value).ownedBytes(), 0u);
    auto w = test::constantVolume(4, 4, 4, 3);
    w->hu[0] = -2000;
    w->padding = -2000.0f;
    DerivedFields g(w);
    EXPECT_NE(g.field(Operand::Value).data.data(), w->hu.data());
    EXPECT_EQ(g.field(Operand::Value).ownedBytes(), w->hu.size() * sizeof(float));
}

}  // namespace
}  // namespace hdrvr
