// The one progress callback: both listener forms see the same reports; counted reports and parts of
// larger work give the fraction the listener sees.
#include "core/progress.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using hdrvr::ProgressCallback;
using hdrvr::ProgressReport;

TEST(Progress, EmptyCallbacksStayEmpty) {
    EXPECT_FALSE(ProgressCallback{});
    EXPECT_FALSE(ProgressCallback(nullptr));
    EXPECT_FALSE(ProgressCallback(std::function<bool(double, std::string_view)>{}));
    EXPECT_FALSE(ProgressCallback(std::function<bool(const ProgressReport&)>{}));
    EXPECT_FALSE(hdrvr::progressPart({}, ProgressReport::fractionOf("x", 0), 0, 1));
}

TEST(Progress, ABarListenerSeesFractionAndStageOfCountedReports) {
    double fraction = -1;
    std::string stage;
    const ProgressCallback p = [&](double f, std::string_view s) {
        fraction = f;
        stage = s;
        return f < 0.5;
    };
    ASSERT_TRUE(p);
    EXPECT_TRUE(p("decode", 30, 120, "files"));
    EXPECT_DOUBLE_EQ(fraction, 0.25);
    EXPECT_EQ(stage, "decode");
    EXPECT_FALSE(p(0.75, "render"));  // the listener's false is the caller's cancel
    EXPECT_DOUBLE_EQ(fraction, 0.75);
    EXPECT_EQ(stage, "render");
}

TEST(Progress, AReportListenerSeesCountsAndUnits) {
    std::vector<ProgressReport> seen;
    std::vector<std::string> units;  // the views die with the call
    const ProgressCallback p = [&](const ProgressReport& r) {
        seen.push_back(r);
        units.emplace_back(r.unit);
        return true;
    };
    EXPECT_TRUE(p("scan", 64, 256, "files"));
    EXPECT_TRUE(p(0.5, "render"));
    EXPECT_TRUE(p("empty", 0, 0, "files"));  // nothing to count: fraction 0, no division by zero
    ASSERT_EQ(seen.size(), 3u);
    EXPECT_EQ(seen[0].done, 64);
    EXPECT_EQ(seen[0].total, 256);
    EXPECT_EQ(units[0], "files");
    EXPECT_DOUBLE_EQ(seen[0].fraction, 0.25);
    EXPECT_EQ(seen[1].total, 0);  // a fraction-only report counts nothing
    EXPECT_DOUBLE_EQ(seen[1].fraction, 0.5);
    EXPECT_DOUBLE_EQ(seen[2].fraction, 0.0);
}

TEST(Progress, APartMovesTheWholeWithinItsShare) {
    std::vector<ProgressReport> seen;
    bool go = true;
    const ProgressCallback outer = [&](const ProgressReport& r) {
        seen.push_back(r);
        return go;
    };
    // Setting 2 of 8 takes [0.25, 0.375) of the benchmark.
    const ProgressCallback part = hdrvr::progressPart(outer, ProgressReport::counted("bench render", 2, 8, "settings"), 0.25, 0.375);
    EXPECT_TRUE(part("render", 0, 10, "tiles"));
    EXPECT_TRUE(part("render", 5, 10, "tiles"));
    go = false;
    EXPECT_FALSE(part("render", 10, 10, "tiles"));  // cancelling the whole cancels the part
    ASSERT_EQ(seen.size(), 3u);
    for (const auto& r : seen) {
        EXPECT_EQ(r.stage, "bench render");
        EXPECT_EQ(r.done, 2);
        EXPECT_EQ(r.total, 8);
    }
    EXPECT_DOUBLE_EQ(seen[0].fraction, 0.25);
    EXPECT_DOUBLE_EQ(seen[1].fraction, 0.3125);
    EXPECT_DOUBLE_EQ(seen[2].fraction, 0.375);
}
