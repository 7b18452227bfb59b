// Runs the real `hdrvr` executable: the CLI conventions (--json, exit codes, one-line errors).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct CliRun {
    int code = -1;
    std::string out, err;
};

CliRun hdrvr(const std::string& args) {
    const fs::path errFile = fs::temp_directory_path() / ("hdrvr_cli_err_" + std::to_string(::getpid()));
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr " + args + " 2>" + errFile.string();
    CliRun r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(errFile);
    r.err.assign(std::istreambuf_iterator<char>(e), {});
    fs::remove(errFile);
    return r;
}

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("hdrvr_cli_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

}  // namespace

TEST(Cli, DisplayShowGivesThePapersJndCounts) {
    for (auto [name, jnds] : {std::pair{"hdr-projector-2700", 962}, std::pair{"hdr-led-8500", 1139}}) {
        const CliRun r = hdrvr(std::string("display show ") + name + " --json");
        ASSERT_EQ(r.code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(std::floor(j["jnd_max"].get<double>()), jnds) << name;
        for (const char* k : {"name", "kind", "peak_cd_m2", "black_cd_m2", "ambient_cd_m2", "contrast", "jnd_min", "jnd_steps"})
            EXPECT_TRUE(j.contains(k)) << k;
    }
    const auto hdr10 = nlohmann::json::parse(hdrvr("display show hdr10-pq-1000 --json").out);
    EXPECT_TRUE(hdr10["extrapolated"]["jnd_min"].get<bool>()) << "0.005 cd/m² black lies below the GSDF's range";
}

TEST(Cli, DisplayListFindsTheBuiltins) {
    const CliRun r = hdrvr("display list --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GE(j["displays"].size(), 5u);
}

TEST(Cli, JndBothWays) {
    const auto a = nlohmann::json::parse(hdrvr("jnd --luminance 100 --json").out);
    const double j = a["jnd"].get<double>();
    EXPECT_NEAR(j, 476.38, 0.01);
    const auto b = nlohmann::json::parse(hdrvr("jnd --index " + std::to_string(j) + " --json").out);
    EXPECT_NEAR(b["luminance_cd_m2"].get<double>(), 100.0, 1e-3);
    EXPECT_TRUE(nlohmann::json::parse(hdrvr("jnd -L 0 --json").out)["extrapolated"].get<bool>());
}

TEST(Cli, ErrorsAreOneLineWithDocumentedCodes) {
    const CliRun usage = hdrvr("jnd --luminance");
    EXPECT_EQ(usage.code, 2);
    const CliRun neg = hdrvr("jnd --luminance -5");
    EXPECT_EQ(neg.code, 3);
    EXPECT_NE(neg.err.find("--luminance"), std::string::npos) << neg.err;
    const CliRun unknown = hdrvr("display show no-such-display");
    EXPECT_EQ(unknown.code, 3);
    EXPECT_NE(unknown.err.find("hdr-led-8500"), std::string::npos) << "lists the known names: " << unknown.err;
    EXPECT_EQ(std::count(unknown.err.begin(), unknown.err.end(), '\n'), 1) << unknown.err;

    const fs::path dir = tempDir("badprofile");
    std::ofstream(dir / "broken.json") << R"({"name":"broken","kind":"sdr","peak_cd_m2":0.5,"black_cd_m2":0.8,"panel":{"response":"gamma"}})";
    const CliRun bad = hdrvr("display show " + (dir / "broken.json").string());
    EXPECT_EQ(bad.code, 3);
    EXPECT_NE(bad.err.find("black 0.8 cd/m² is not below peak 0.5"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("broken.json"), std::string::npos) << bad.err;
    fs::remove_all(dir);
}

TEST(Cli, PresentBuiltinWritesEverythingAndTonemapSeries) {
    const fs::path dir = tempDir("present");
    const CliRun r = hdrvr("present --size 320x180 --out " + (dir / "out").string() + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rep = nlohmann::json::parse(r.out);
    for (const auto& f : rep["files"]) EXPECT_TRUE(fs::exists(dir / "out" / f.get<std::string>())) << f;
    EXPECT_TRUE(fs::exists(dir / "out" / "input.exr"));
    EXPECT_GT(rep["jnd_error"]["max"].get<double>(), 1.0) << "the built-in image's sharp edges must show as error";

    const CliRun t = hdrvr("tonemap " + (dir / "out" / "simulated.exr").string() + " -e 0 2 4 --out " + (dir / "tm.png").string());
    ASSERT_EQ(t.code, 0) << t.err;
    for (const char* s : {"tm_+0stops.png", "tm_+2stops.png", "tm_+4stops.png"}) EXPECT_TRUE(fs::exists(dir / s)) << s;

    const CliRun missing = hdrvr("present " + (dir / "nope.exr").string() + " --out " + (dir / "o2").string());
    EXPECT_EQ(missing.code, 3);
    EXPECT_NE(missing.err.find("nope.exr"), std::string::npos);
    fs::remove_all(dir);
}
