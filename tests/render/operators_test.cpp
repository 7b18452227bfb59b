// The operator table (render/operators.h): every row parses back from its name, its flags follow from
// its kind and operand, an unknown name is an error naming all of them, and every row renders.
#include "render/operators.h"

#include "core/error.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace hdrvr {
namespace {

class OperatorRow : public ::testing::TestWithParam<OperatorInfo> {};

TEST_P(OperatorRow, NameParsesBackAndFlagsFollowFromKindAndOperand) {
    const OperatorInfo& o = GetParam();
    EXPECT_EQ(parseOperator(o.name), o.op);
    EXPECT_STREQ(toString(o.op), o.name);
    EXPECT_EQ(&operatorInfo(o.op), &kOperators[size_t(o.op)]);
    EXPECT_EQ(kindOf(o.op), o.kind);
    EXPECT_EQ(operandOf(o.op), o.operand);
    EXPECT_EQ(o.order_independent, o.kind != OperatorKind::Dvr);
    EXPECT_EQ(o.preintegrable, o.kind != OperatorKind::Max);
    EXPECT_EQ(o.needs_gradient, o.operand != Operand::Value);
    EXPECT_FALSE(std::string(o.label).empty());
    EXPECT_FALSE(std::string(o.description).empty());
    // The CLI name says the kind and the operand ("sum-gradient"), DVR aside.
    if (o.kind != OperatorKind::Dvr) {
        EXPECT_EQ(std::string(o.name), std::string(o.kind == OperatorKind::Sum ? "sum-" : "max-") + toString(o.operand));
    }
}

TEST_P(OperatorRow, RendersFiniteWithItsOwnRamp) {
    // A 12×10×6 volume with structure (value and gradient vary): each operator's ramp over its own
    // operand gives a finite image with something above black.
    const OperatorInfo& o = GetParam();
    const auto p = test::profile();
    auto v = test::constantVolume(12, 10, 6, 0);
    for (size_t i = 0; i < v->hu.size(); ++i) v->hu[i] = float((i * 37) % 11) * 100.0f;
    DerivedFields f(v);
    const RenderTables t = bind(linearRamp(f, o.operand, p), p, o.op, f);
    Camera cam;
    cam.width = cam.height = 16;
    const RenderResult r = CpuRaycaster().render(f, t, cam, {});
    double top = 0;
    for (float L : r.luminance.data) {
        ASSERT_TRUE(std::isfinite(L)) << o.name;
        top = std::max(top, double(L));
    }
    EXPECT_GT(top, t.black_cd_m2) << o.name;
    EXPECT_EQ(!r.projected.data.empty(), o.kind == OperatorKind::Max) << o.name;
}

INSTANTIATE_TEST_SUITE_P(Table, OperatorRow, ::testing::ValuesIn(kOperators),
                         [](const ::testing::TestParamInfo<OperatorInfo>& i) {
                             std::string n = i.param.name;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });

TEST(Operators, NamesAreUniqueAndListedInOrder) {
    std::set<std::string> seen;
    for (const OperatorInfo& o : kOperators) EXPECT_TRUE(seen.insert(o.name).second) << o.name;
    EXPECT_EQ(operatorNames().size(), kOperators.size());
    EXPECT_EQ(operatorNames().front(), "dvr");
}

TEST(Operators, UnknownNameIsAnErrorListingEveryName) {
    for (const char* bad : {"mip", "", "DVR", "max", "sum-value "}) {
        try {
            parseOperator(bad);
            ADD_FAILURE() << "'" << bad << "' parsed";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(std::string("'") + bad + "'"), std::string::npos) << m;
            for (const OperatorInfo& o : kOperators) EXPECT_NE(m.find(o.name), std::string::npos) << m;
        }
    }
}

}  // namespace
}  // namespace hdrvr
