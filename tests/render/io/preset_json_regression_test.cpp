// Inputs the fuzzers found (tests/fuzz/corpus/*/regression_*): each must be refused cleanly.
#include "core/error.h"
#include "render/io/preset_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

TEST(PresetRegressions, FieldsOfTheWrongJsonTypeAreInputErrors) {
    const std::filesystem::path dir = std::filesystem::path(HDRVR_SOURCE_RESOURCES) / ".." / "tests" / "fuzz" / "corpus" / "preset";
    int seen = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().filename().string().rfind("regression_", 0) != 0) continue;
        std::ifstream in(e.path());
        std::stringstream ss;
        ss << in.rdbuf();
        EXPECT_THROW(hdrvr::parsePreset(ss.str(), e.path().filename().string()), hdrvr::InputError) << e.path();
        ++seen;
    }
    EXPECT_GE(seen, 2);
    try {
        hdrvr::parsePreset(R"({"name": [1, 2], "operator": "dvr", "level": [[0, 0], [1, 1]]})", "x.json");
        FAIL();
    } catch (const hdrvr::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("x.json"), std::string::npos) << e.what();
    }
}
