// `hdrvr presets list` and `hdrvr render --tf NAME`: the built-in presets, a user's own from
// $XDG_CONFIG_HOME/hdrvr/presets (shadowing a built-in one of the same name), a broken user preset
// named while the rest are listed, and a preset's operator taken unless --operator says otherwise.
#include "support/run_cli.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace {

namespace fs = std::filesystem;

// XDG_CONFIG_HOME for the hdrvr processes a test starts (they inherit it), restored afterwards.
struct UserConfig {
    fs::path dir;
    explicit UserConfig(const std::string& name) : dir(hdrvr::test::freshTempDir(name)) {
        fs::create_directories(dir / "hdrvr" / "presets");
        ::setenv("XDG_CONFIG_HOME", dir.c_str(), 1);
    }
    ~UserConfig() {
        ::unsetenv("XDG_CONFIG_HOME");
        fs::remove_all(dir);
    }
    void write(const std::string& file, const std::string& text) const {
        std::ofstream(dir / "hdrvr" / "presets" / file) << text;
    }
};

std::map<std::string, nlohmann::json> presetsByName(const std::string& jsonText) {
    std::map<std::string, nlohmann::json> out;
    const auto j = nlohmann::json::parse(jsonText);  // kept: a range-for over a temporary's member dangles
    for (const auto& p : j.at("presets")) out[p.at("name").get<std::string>()] = p;
    return out;
}

TEST(PresetsCli, ListsTheBuiltInPresetsWithTheirOperators) {
    const UserConfig config("presets_builtin");  // an empty user folder: only the built-in ones
    const auto run = hdrvr::test::runHdrvr("presets list --json");
    ASSERT_EQ(run.code, 0) << run.err;
    const auto presets = presetsByName(run.out);
    ASSERT_TRUE(presets.count("ct-bone-max")) << run.out;
    EXPECT_EQ(presets.at("ct-bone-max").at("operator"), "max-value");
    EXPECT_EQ(presets.at("ct-bone-max").at("source"), "built-in");
    EXPECT_FALSE(presets.at("ct-bone-max").at("description").get<std::string>().empty());
    for (const auto& [name, p] : presets) {
        EXPECT_EQ(p.at("source"), "built-in") << name;
        EXPECT_TRUE(fs::exists(p.at("file").get<std::string>())) << name;
    }
    const auto text = hdrvr::test::runHdrvr("presets list");
    ASSERT_EQ(text.code, 0) << text.err;
    EXPECT_NE(text.out.find("ct-bone-max"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("max-value"), std::string::npos) << text.out;
}

TEST(PresetsCli, AUserPresetShadowsTheBuiltInOneAndABrokenOneIsNamed) {
    const UserConfig config("presets_user");
    config.write("mine.json", R"({"name": "ct-bone-max", "description": "my own MIP", "operator": "max-value",
                                  "unit": "fraction", "level": [[0, 0], [1000, 1]]})");
    config.write("lung.json", R"({"name": "my-lung", "description": "lung window", "operator": "dvr",
                                  "unit": "fraction", "level": [[-1000, 0], [-400, 0.5]]})");
    config.write("broken.json", R"({"name": "broken", "operator": "no-such-operator"})");
    const auto run = hdrvr::test::runHdrvr("presets list --json");
    ASSERT_EQ(run.code, 0) << run.err;
    const auto presets = presetsByName(run.out);
    ASSERT_TRUE(presets.count("ct-bone-max") && presets.count("my-lung")) << run.out;
    EXPECT_EQ(presets.at("ct-bone-max").at("source"), "user");
    EXPECT_EQ(presets.at("ct-bone-max").at("description"), "my own MIP");
    EXPECT_EQ(presets.at("my-lung").at("source"), "user");
    EXPECT_TRUE(presets.count("ct-skin-bone-dvr")) << "the built-in presets are still listed";
    EXPECT_FALSE(presets.count("broken"));
    EXPECT_NE(run.err.find("broken.json"), std::string::npos) << run.err;
}

TEST(PresetsCli, RenderTakesAPresetsNameAndItsOperator) {
    const UserConfig config("presets_render");
    const fs::path out = config.dir / "out";
    auto run = hdrvr::test::runHdrvr("-q render --tf ct-bone-max --size 48x48 --out " + out.string());
    ASSERT_EQ(run.code, 0) << run.err;
    std::ifstream tf(out / "tf.json");
    EXPECT_EQ(nlohmann::json::parse(tf).at("operator"), "max-value") << "the preset's operator, --operator not given";
    // --operator that does not fit the preset: a clear error, nothing written.
    run = hdrvr::test::runHdrvr("-q render --tf ct-bone-max --operator dvr --size 48x48 --out " + (config.dir / "o2").string());
    EXPECT_EQ(run.code, 3);
    EXPECT_NE(run.err.find("is for operator max-value, not dvr"), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(config.dir / "o2"));
    // A mistyped name: the nearest preset suggested, the list given.
    run = hdrvr::test::runHdrvr("-q render --tf ct-bone-mx --size 48x48 --out " + (config.dir / "o3").string());
    EXPECT_EQ(run.code, 3);
    EXPECT_NE(run.err.find("did you mean 'ct-bone-max'"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("ct-skin-bone-dvr"), std::string::npos) << run.err;
}

}  // namespace
