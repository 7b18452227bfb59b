// `hdrvr bench accuracy` end to end, small: the closed-form scenes and the CT head against its
// converged reference, which is itself checked at the finest step a render may take.
#include "support/run_cli.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;

TEST(BenchAccuracyCli, MeasuresTheAnalyticScenesAndTheCtHead) {
    const fs::path head = fs::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead";
    if (!fs::exists(head)) GTEST_SKIP() << "shared data not found at " << head;
    const fs::path out = hdrvr::test::freshTempDir("bench_accuracy") / "out";
    const auto run = hdrvr::test::runHdrvr("-q bench accuracy --head " + head.string() +
                                           " --head-size 32 --steps 1 --reps 1 --json --out " + out.string());
    ASSERT_EQ(run.code, 0) << run.err;
    const auto j = nlohmann::json::parse(run.out);
    std::set<std::string> scenes;
    for (const auto& row : j.at("rows")) {
        scenes.insert(row.at("scene").get<std::string>());
        const auto& e = row.at("jnd_error");
        EXPECT_TRUE(std::isfinite(e.at("p99").get<double>()) && e.at("p99").get<double>() >= 0) << row.dump();
        EXPECT_EQ(e.at("nonfinite").get<int>(), 0) << row.dump();
    }
    EXPECT_TRUE(scenes.count("ct-head")) << "no CT-head rows: " << run.out.substr(0, 400);
    EXPECT_TRUE(scenes.count("sphere-tau1") && scenes.count("cube-max")) << run.out.substr(0, 400);
    EXPECT_TRUE(fs::exists(out / "accuracy.csv"));
    EXPECT_TRUE(fs::exists(out / "accuracy.png"));
    fs::remove_all(out.parent_path());
}

}  // namespace
