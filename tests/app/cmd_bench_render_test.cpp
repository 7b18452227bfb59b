// `hdrvr bench render` end to end, small: the lossless search over several views (each operator's
// pick within the bound, every candidate that is not never picked) and VTK's fixed-point mapper over
// the same views (needs an X server: run under xvfb-run -a, as CI does).
#include "support/run_cli.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;

// The bound the bench states (app/bench_lossless.h), in JND.
constexpr double kP99 = 1.0, kMax = 5.0;
const char* const kLosslessOps[] = {"dvr", "max-value", "sum-value", "sum-gradient", "sum-product"};

fs::path head() { return fs::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead"; }

nlohmann::json benchJson(const std::string& args) {
    const auto run = hdrvr::test::runHdrvr("-q bench render " + args + " --only lossless --json");
    EXPECT_EQ(run.code, 0) << run.err;
    return run.code == 0 ? nlohmann::json::parse(run.out) : nlohmann::json::object();
}

bool withinBound(const nlohmann::json& c) {
    return c.at("p99").get<double>() <= kP99 && c.at("max").get<double>() <= kMax && c.at("nonfinite").get<int>() == 0;
}

// Every operator has a pick within the bound, the fastest of the candidates timed over every view;
// no candidate outside the bound is the pick, and the `ok` flags say which are within it.
void expectPicksWithinBound(const nlohmann::json& j, std::size_t views) {
    ASSERT_TRUE(j.contains("lossless")) << j.dump().substr(0, 400);
    int failing = 0;
    for (const char* op : kLosslessOps) {
        SCOPED_TRACE(op);
        ASSERT_TRUE(j["lossless"].contains(op));
        const auto& e = j["lossless"][op];
        ASSERT_TRUE(e.at("setting").is_object()) << e.dump();
        for (const char* k : {"label", "step_voxels", "preintegrate", "split_at_cells"}) EXPECT_TRUE(e["setting"].contains(k)) << k;
        const double ms = e.at("ms").get<double>();
        EXPECT_GT(ms, 0);
        const auto& err = e.at("jnd_error");
        EXPECT_LE(err.at("p99").get<double>(), kP99);
        EXPECT_LE(err.at("max").get<double>(), kMax);
        EXPECT_LE(err.at("mean").get<double>(), err.at("max").get<double>());
        EXPECT_EQ(err.at("nonfinite").get<int>(), 0);
        bool pickAmongCandidates = false;
        for (const auto& c : e.at("candidates")) {
            const bool ok = c.at("ok").get<bool>();
            EXPECT_EQ(ok, withinBound(c)) << c.dump();
            const bool isPick = c["setting"]["label"] == e["setting"]["label"];
            if (!ok) {
                ++failing;
                EXPECT_FALSE(isPick) << "a candidate outside the bound was picked: " << c.dump();
            }
            if (isPick) {
                pickAmongCandidates = true;
                EXPECT_DOUBLE_EQ(c.at("p99").get<double>(), err.at("p99").get<double>());
                EXPECT_DOUBLE_EQ(c.at("ms").get<double>(), ms);
            }
            // The pick is the fastest of those within the bound timed over every view.
            if (ok && c.at("timed_views").get<std::size_t>() == views) {
                EXPECT_LE(ms, c.at("ms").get<double>()) << c.dump();
            }
        }
        EXPECT_TRUE(pickAmongCandidates) << e.dump();
    }
    // The search is not vacuous: some candidates are outside the bound at this size.
    EXPECT_GT(failing, 0);
}

TEST(BenchRenderCli, LosslessPicksTheFastestSettingWithinTheBoundPerOperator) {
    if (!fs::exists(head())) GTEST_SKIP() << "shared data not found at " << head();
    const auto j = benchJson("--volume " + head().string() + " --size 48 --views 2x1 --no-vtk");
    expectPicksWithinBound(j, 2);
    ASSERT_EQ(j.at("lossless_views").at("views").size(), 2u);
    EXPECT_EQ(j["lossless_views"]["views"][1]["azimuth"].get<double>(), 180.0);
    EXPECT_EQ(j["lossless_views"]["views"][1]["elevation"].get<double>(), 10.0);
    EXPECT_EQ(j["lossless_views"].at("error_views").size(), 2u);
    for (const char* op : kLosslessOps) {
        const auto& e = j["lossless"][op];
        EXPECT_TRUE(e.at("vtk_ms").is_null()) << op;
        EXPECT_TRUE(e.at("ratio").is_null()) << op;
        EXPECT_EQ(e.at("vtk_reason").get<std::string>(), "--no-vtk") << op;
    }
    EXPECT_EQ(j.at("volume").at("dvr_tf").get<std::string>(), "Stanford head, raw levels 900..1600");
}

TEST(BenchRenderCli, LosslessMeasuresErrorsOnTheErrorViewsAndTimesThePickOnAll) {
    if (!fs::exists(head())) GTEST_SKIP() << "shared data not found at " << head();
    const auto j = benchJson("--head " + head().string() + " --size 32 --views 4x1 --error-views 2 --no-vtk");
    expectPicksWithinBound(j, 4);
    const auto& ev = j.at("lossless_views").at("error_views");
    ASSERT_EQ(ev.size(), 2u);
    EXPECT_EQ(ev[0]["azimuth"].get<double>(), 0.0);
    EXPECT_EQ(ev[1]["azimuth"].get<double>(), 180.0);
    for (const char* op : kLosslessOps) {
        const auto& e = j["lossless"][op];
        for (const auto& c : e["candidates"]) {
            const auto n = c.at("timed_views").get<std::size_t>();
            // Outside the bound: timed on the error views only; a pick: on every view.
            if (!c["ok"].get<bool>()) {
                EXPECT_EQ(n, 2u) << c.dump();
            }
            if (c["setting"]["label"] == e["setting"]["label"]) {
                EXPECT_EQ(n, 4u) << c.dump();
            }
        }
    }
}

TEST(BenchRenderCli, LosslessOnTheBuiltInPhantomUsesTheAutomaticDvrTf) {
    const auto j = benchJson("--volume builtin --size 32 --views 1x1 --no-vtk");
    expectPicksWithinBound(j, 1);
    EXPECT_EQ(j.at("volume").at("dvr_tf").get<std::string>().rfind("automatic DVR TF", 0), 0u) << j["volume"].dump();
}

TEST(BenchRenderCli, RefusesAViewGridOrErrorViewCountThatDoesNotFit) {
    const auto bad = hdrvr::test::runHdrvr("-q bench render --views 8y2 --no-vtk");
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--views '8y2'"), std::string::npos) << bad.err;
    const auto wide = hdrvr::test::runHdrvr("-q bench render --views 361x1 --no-vtk");
    EXPECT_EQ(wide.code, 2);
    EXPECT_NE(wide.err.find("AZ in 1..360"), std::string::npos) << wide.err;
    const auto tall = hdrvr::test::runHdrvr("-q bench render --views 8x4 --no-vtk");
    EXPECT_EQ(tall.code, 2);
    EXPECT_NE(tall.err.find("EL in 1..3"), std::string::npos) << tall.err;
    const auto tooMany = hdrvr::test::runHdrvr("-q bench render --views 8x2 --error-views 17 --no-vtk");
    EXPECT_EQ(tooMany.code, 2);
    EXPECT_NE(tooMany.err.find("--error-views 17: expected 1..16"), std::string::npos) << tooMany.err;
    const auto notANumber = hdrvr::test::runHdrvr("-q bench render --error-views 4x1 --no-vtk");
    EXPECT_EQ(notANumber.code, 2);
    EXPECT_NE(notANumber.err.find("--error-views '4x1'"), std::string::npos) << notANumber.err;
}

// VTK's fixed-point mapper over the same views: its median time and the ratio to ours; sums have no
// VTK peer and say so.
TEST(BenchRenderCli, LosslessTimesVtkOverTheSameViews) {
    if (!fs::exists(head())) GTEST_SKIP() << "shared data not found at " << head();
    ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "VTK needs an X server: run under xvfb-run -a";
    const auto j = benchJson("--volume " + head().string() + " --size 48 --views 2x1");
    expectPicksWithinBound(j, 2);
    EXPECT_TRUE(j.at("vtk").get<bool>());
    for (const char* op : {"dvr", "max-value"}) {
        SCOPED_TRACE(op);
        const auto& e = j["lossless"][op];
        const double vtk = e.at("vtk_ms").get<double>(), ms = e.at("ms").get<double>();
        EXPECT_GT(vtk, 0);
        EXPECT_NEAR(e.at("ratio").get<double>(), vtk / ms, 1e-9 * vtk / ms);
        // VTK at step 1 with 8-bit read-back is far from the converged image (tens of JND p99 at 512²).
        EXPECT_GT(e.at("vtk_jnd_error").at("p99").get<double>(), e.at("jnd_error").at("p99").get<double>());
    }
    for (const char* op : {"sum-value", "sum-gradient", "sum-product"}) {
        const auto& e = j["lossless"][op];
        EXPECT_TRUE(e.at("vtk_ms").is_null()) << op;
        EXPECT_NE(e.at("vtk_reason").get<std::string>().find("no sum peer"), std::string::npos) << op;
    }
}

}  // namespace
