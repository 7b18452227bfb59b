// `hdrvr import` and `hdrvr phantom` as a user runs them: the JSON schema of the issue, patient
// identity hidden unless --show-phi, NRRD output, documented exit codes.
#include "render/io/nrrd.h"
#include "support/dicom_files.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>

namespace hdrvr {
namespace {

struct Run {
    int code = -1;
    std::string out;
};

Run hdrvrRun(const std::string& args) {
    Run r;
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr " + args + " 2>/dev/null";
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

const std::string kMixed = test::sharedData() + "/ct_head_philips_mixed_series/dicom";

TEST(ImportCli, JsonListHasTheIssueSchemaAndNoPhi) {
    const auto r = hdrvrRun("import " + kMixed + " --json");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("skipped_files"));
    EXPECT_EQ(j["skipped_files"].get<int>(), 0);
    int volumes = 0;
    for (const auto& s : j["series"]) {
        for (const char* key : {"uid", "modality", "description", "dims", "spacing_mm", "slices", "transfer_syntaxes", "warnings"})
            EXPECT_TRUE(s.contains(key)) << key;
        EXPECT_FALSE(s.contains("patient_name"));
        if (s["kind"] == "volume") {
            ++volumes;
            EXPECT_EQ(s["dims"], (nlohmann::json{512, 512, 28}));
        }
    }
    EXPECT_EQ(volumes, 1);
}

TEST(ImportCli, PatientIdentityOnlyWithShowPhi) {
    const auto dir = std::filesystem::temp_directory_path() / ("hdrvr-cli-phantom-" + std::to_string(::getpid()));
    ASSERT_EQ(hdrvrRun("phantom --out " + dir.string()).code, 0);
    const auto plain = hdrvrRun("import " + dir.string());
    const auto json = hdrvrRun("import " + dir.string() + " --json");
    const auto phi = hdrvrRun("import " + dir.string() + " --json --show-phi");
    // writeHeadPhantom's patient: "PHANTOM^HEAD", ID "HDRVR-PHANTOM".
    for (const auto* r : {&plain, &json}) {
        EXPECT_EQ(r->code, 0);
        EXPECT_EQ(r->out.find("PHANTOM^HEAD"), std::string::npos);
        EXPECT_EQ(r->out.find("HDRVR-PHANTOM"), std::string::npos);
    }
    EXPECT_NE(phi.out.find("PHANTOM^HEAD"), std::string::npos);
    EXPECT_NE(phi.out.find("HDRVR-PHANTOM"), std::string::npos);

    const auto nrrd = dir / "phantom.nrrd";
    const auto load = hdrvrRun("import " + dir.string() + " --series 0 --out " + nrrd.string() + " --json");
    ASSERT_EQ(load.code, 0) << load.out;
    const auto j = nlohmann::json::parse(load.out);
    EXPECT_EQ(j["volume"]["hu_min"].get<double>(), -1000);
    EXPECT_EQ(j["volume"]["hu_max"].get<double>(), 2800);
    EXPECT_FALSE(j["volume"]["tilt_corrected"].get<bool>());
    EXPECT_FALSE(j["volume"]["resampled"].get<bool>());
    const auto v = readNrrd(nrrd);
    EXPECT_EQ(v.dims, (std::array<int, 3>{160, 160, 64}));
    EXPECT_NEAR(v.spacing_mm[2], 2.5, 1e-9);
    EXPECT_EQ(load.out.find("PHANTOM^HEAD"), std::string::npos);
    std::filesystem::remove_all(dir);
}

TEST(ImportCli, ExitCodes) {
    EXPECT_EQ(hdrvrRun("import /nonexistent/hdrvr").code, 3);
    EXPECT_EQ(hdrvrRun("import " + kMixed + " --series 99").code, 3);
    EXPECT_EQ(hdrvrRun("import " + kMixed + " --out /tmp/x.nrrd").code, 2);  // --out needs --series
    EXPECT_EQ(hdrvrRun("import " + kMixed + " --series 1 --out /nonexistent/dir/x.nrrd").code, 4);
}

// A folder name in a legacy encoding (Latin-1 "phé") is not UTF-8: the listing, --json and the
// render report stay valid, with the bad byte replaced; the marker of hdrvr's own result folder is
// not counted as a skipped file.
TEST(ImportCli, AFolderNameThatIsNotUtf8BreaksNeitherJsonNorRender) {
    const auto base = std::filesystem::temp_directory_path() / ("hdrvr-cli-latin1-" + std::to_string(::getpid()));
    const std::string dir = (base / "ph\xE9").string();
    ASSERT_EQ(hdrvrRun("phantom --size 32 --slices 8 --out '" + dir + "'").code, 0);
    const auto json = hdrvrRun("import '" + dir + "' --json");
    ASSERT_EQ(json.code, 0) << json.out;
    const auto j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j["skipped_files"].get<int>(), 0) << json.out;
    EXPECT_EQ(hdrvrRun("import '" + dir + "'").code, 0);
    const std::string out = (base / "render").string();
    const auto render = hdrvrRun("render '" + dir + "' --size 32x32 --show-phi --out " + out);
    ASSERT_EQ(render.code, 0) << render.out;
    const auto report = test::readJson(out + "/report.json");
    EXPECT_NE(report["input"].get<std::string>().find("ph\xEF\xBF\xBD"), std::string::npos) << report["input"];
    std::filesystem::remove_all(base);
}

}  // namespace
}  // namespace hdrvr
