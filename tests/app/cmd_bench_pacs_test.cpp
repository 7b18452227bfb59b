// `hdrvr bench pacs` end to end, small: a private Orthanc filled with a phantom series, hdrvr's
// C-GET, C-MOVE and WADO-RS against getscu, movescu and curl, each retrieve checked complete by the
// benchmark.
#include "support/run_cli.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using hdrvr::test::runHdrvr;

TEST(BenchPacsCli, RetrievesTheSeriesByEveryMethodAndReportsRatiosAgainstDcmtk) {
    const fs::path work = hdrvr::test::freshTempDir("bench_pacs");
    fs::remove_all(work);
    const auto run = runHdrvr("bench pacs --size 32 --slices 6 --repeat 1 --json --work " + work.string());
    ASSERT_EQ(run.code, 0) << run.err;
    const auto j = nlohmann::json::parse(run.out);
    EXPECT_EQ(j.at("instances").get<int>(), 6);
    EXPECT_GT(j.at("bytes").get<double>(), 6 * 32 * 32 * 2);
    // hdrvr turns Nagle's algorithm off for its associations, and the archive and peers inherit it.
    EXPECT_EQ(j.at("tcp_nodelay").get<std::string>(), "1");
    for (const auto& [method, peer] : {std::pair{"C-GET", "getscu"}, std::pair{"C-MOVE", "movescu"}, std::pair{"WADO-RS", "curl"}}) {
        const auto& m = j.at(method);
        const double ours = m.at("hdrvr_seconds").get<double>(), theirs = m.at(std::string(peer) + "_seconds").get<double>();
        EXPECT_GT(ours, 0) << method;
        EXPECT_GT(theirs, 0) << method;
        EXPECT_NEAR(m.at(std::string("ratio_") + peer + "_over_hdrvr").get<double>(), theirs / ours, 1e-9 * theirs / ours) << method;
    }
    // The series and the retrieved copies are in the work folder; the archive's storage too.
    EXPECT_TRUE(fs::exists(work / "archive" / "orthanc.json"));
    fs::remove_all(work);
}

TEST(BenchPacsCli, RefusesAWorkFolderThatHoldsFiles) {
    const fs::path work = hdrvr::test::freshTempDir("bench_pacs_busy");
    std::ofstream(work / "keep.txt") << "the user's\n";
    const auto run = runHdrvr("bench pacs --size 32 --slices 4 --work " + work.string());
    EXPECT_EQ(run.code, 2) << run.err;
    EXPECT_NE(run.err.find(work.string()), std::string::npos) << run.err;
    EXPECT_TRUE(fs::exists(work / "keep.txt"));
    fs::remove_all(work);
}

}  // namespace
