#include "hdr/display/display_profile.h"
#include "core/error.h"
#include "hdr/io/profile_json.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace hdrvr;

namespace {
ProfileLibrary builtin() { return ProfileLibrary({std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays"}); }

std::string messageOf(const std::string& json) {
    try {
        parseDisplayProfile(json, "test.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

const char* kGood = R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.75,
  "panel":{"response":"gamma","gamma":2.2,"bits":8}})";
}  // namespace

TEST(DisplayProfile, BuiltinsHaveThePapersJndBudgets) {
    const auto lib = builtin();
    EXPECT_EQ(std::floor(lib.load("hdr-projector-2700").jndMax().value), 962);
    EXPECT_EQ(std::floor(lib.load("hdr-led-8500").jndMax().value), 1139);
    for (const char* n : {"lcd-desktop-300", "lcd-medical-800", "hdr10-pq-1000"}) {
        const auto p = lib.load(n);
        EXPECT_GT(p.jndSteps(), 100) << n;
        EXPECT_EQ(p.jndSteps(), static_cast<int>(std::floor(p.jndMax().value - p.jndMin().value)));
    }
    EXPECT_NEAR(lib.load("hdr-projector-2700").contrast(), 50000, 1);
    EXPECT_GT(lib.load("hdr-led-8500").contrast(), 150000);
    EXPECT_EQ(lib.names().size(), 5u);
}

TEST(DisplayProfile, AmbientAddsToBothEnds) {
    auto p = parseDisplayProfile(kGood, "x");
    std::string withAmbient = kGood;
    withAmbient.insert(withAmbient.find("\"panel\""), "\"ambient_cd_m2\": 2.0, ");
    auto q = parseDisplayProfile(withAmbient, "x");
    EXPECT_DOUBLE_EQ(q.minLuminance().cd_m2, 2.75);
    EXPECT_DOUBLE_EQ(q.maxLuminance().cd_m2, 302);
    EXPECT_LT(q.jndSteps(), p.jndSteps());  // ambient costs JNDs at the dark end
}

TEST(DisplayProfile, RoundTripsThroughJson) {
    const auto lib = builtin();
    for (const auto& n : lib.names()) {
        const auto p = lib.load(n);
        const auto q = parseDisplayProfile(displayProfileToJson(p), "round-trip");
        EXPECT_EQ(displayProfileToJson(q), displayProfileToJson(p)) << n;
        EXPECT_EQ(q.jndMax().value, p.jndMax().value);
    }
}

TEST(DisplayProfile, BrokenProfilesAreRefusedByField) {
    struct Case { std::string json, mustMention; };
    const Case cases[] = {
        {R"({"name":"t","kind":"sdr","peak_cd_m2":0.5,"black_cd_m2":0.8,"panel":{"response":"gamma"}})", "black 0.8 cd/m² is not below peak 0.5"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":-3,"black_cd_m2":0.8,"panel":{"response":"gamma"}})", "peak_cd_m2 -3"},
        {R"({"name":"t","kind":"oled","peak_cd_m2":300,"black_cd_m2":0.8,"panel":{"response":"gamma"}})", "'oled' is not one of: dual-modulation, pq, sdr"},
        {R"({"name":"t","kind":"sdr","black_cd_m2":0.8,"panel":{"response":"gamma"}})", "peak_cd_m2 is missing"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.8})", "panel is missing"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.8,"panel":{"response":"gamma"},"peek":1})", "peek is not a known field"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.8,"ambient_cd_m2":-1,"panel":{"response":"gamma"}})", "ambient_cd_m2 -1"},
        {R"({"name":"t","kind":"dual-modulation","peak_cd_m2":300,"black_cd_m2":0.8,"panel":{"response":"gamma"}})", "needs a 'backlight'"},
        {R"({"name":"t","kind":"dual-modulation","peak_cd_m2":300,"black_cd_m2":0.8,"panel":{"response":"gamma"},
            "backlight":{"type":"led","resolution":[4,4],"psf":{"radial":[0,0,0]}}})", "psf.radial sums to 0"},
        {R"({"name":"t","kind":"dual-modulation","peak_cd_m2":300,"black_cd_m2":0.8,"panel":{"response":"gamma"},
            "backlight":{"type":"led","resolution":[4,4],"psf":{"radial":[1,-2]}}})", "psf.radial[1] -2"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.8,"panel":{"response":"table","table":[[0,1],[10,0.5]]}})", "does not increase"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":"bright","black_cd_m2":0.8,"panel":{"response":"gamma"}})", "expected a number"},
        {R"({"name":"t", )", "not valid JSON"},
        {R"({"name":"t","kind":"pq","peak_cd_m2":20000,"black_cd_m2":0.005,"panel":{"response":"gamma"}})", "10000 cd/m²"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":1e300,"black_cd_m2":0.8,"panel":{"response":"gamma"}})",
         "peak_cd_m2 1e+300 cd/m² is not within 1e-06 … 100000 cd/m²"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":1e-9,"panel":{"response":"gamma"}})", "black_cd_m2 1e-09 cd/m² is not within"},
        {R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.8,"ambient_cd_m2":1e6,"panel":{"response":"gamma"}})",
         "ambient_cd_m2 1e+06 cd/m² is not 0 or within"},
    };
    for (const auto& c : cases) {
        const std::string msg = messageOf(c.json);
        EXPECT_NE(msg.find(c.mustMention), std::string::npos) << "message: '" << msg << "'\nexpected to mention: " << c.mustMention;
        EXPECT_NE(msg.find("test.json"), std::string::npos) << msg;
    }
}

TEST(DisplayProfile, UnknownNameListsKnownOnes) {
    try {
        builtin().load("no-such-display");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("hdr-led-8500"), std::string::npos) << e.what();
    }
}

TEST(DisplayProfile, GsdfPanelSpacesDdlsEvenlyInJnd) {
    const auto p = builtin().load("lcd-medical-800");
    const double jStep = (p.jndMax().value - p.jndMin().value) / p.panelMaxDdl();
    for (int ddl : {0, 1, 100, 512, 1022}) {
        const auto L = [&](int d) { return p.minLuminance().cd_m2 + p.panelOutput(d) * (p.peak().cd_m2 - p.black().cd_m2); };
        const double dj = p.levelOf({L(ddl + 1)}) - p.levelOf({L(ddl)});
        EXPECT_NEAR(dj, jStep, 1e-6) << ddl;
    }
}

TEST(DisplayProfile, PanelDriveInvertsOutput) {
    const auto lib = builtin();
    for (const char* n : {"lcd-desktop-300", "lcd-medical-800"}) {
        const auto p = lib.load(n);
        for (double out : {0.0, 0.001, 0.25, 0.5, 1.0}) EXPECT_NEAR(p.panelOutput(p.panelDrive(out)), out, 1e-9) << n;
    }
}
