// PQ monitors: tracking of ST 2084 and the correction LUT, on synthetic monitors with known errors.
#include "hdr/calibration/pq_calibration.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/perception/pq.h"
#include "hdr/io/profile_json.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

using namespace hdrvr;

namespace {
// A 10-bit full-range PQ monitor: black 0.005, peak 1000 cd/m², response f(target) in between, read
// at every 16th code and the last.
MeasurementSet pqMonitor(const std::function<double(double)>& response) {
    MeasurementSet m;
    m.origin = "synthetic";
    m.maxDdl = 1023;
    for (int c = 0; c <= 1023; c += (c == 1008 ? 15 : 16)) {
        const double t = pqDecode(pqSignalFromCode(c, 10, false)).cd_m2;
        const double L = std::clamp(response(t), 0.005, 1000.0);
        if (!m.readings.empty() && !(L > m.readings.back().emitted.cd_m2)) continue;  // the clipped top
        m.readings.push_back({c, {L}, 0});
    }
    if (m.readings.back().ddl != 1023) m.readings.push_back({1023, {1000.0 + 1e-6}, 0});
    return m;
}
}  // namespace

TEST(PqTracking, PerfectMonitorTracksWithinRounding) {
    const auto m = pqMonitor([](double t) { return t; });
    const auto r = assessPqTracking(m, 10, false, {0.0});
    EXPECT_LT(r.maxAbsErrorJnd, 1e-6);
    EXPECT_GT(r.clippedCount, 0);  // codes above 1000 cd/m² (and the black floor) are clipped, not errors
    for (const auto& p : r.points)
        if (p.target.cd_m2 > 1000) {
            EXPECT_TRUE(p.clipped) << p.code;
        }
}

// A monitor 10 % too bright in its mid-tones (gain 1.1 between black and peak): the report shows the
// error in JND; the correction LUT brings every in-range code within one code step of its target.
TEST(PqTracking, GainErrorIsMeasuredAndCorrected) {
    const auto m = pqMonitor([](double t) { return 1.1 * t; });
    const auto r = assessPqTracking(m, 10, false, {0.1});
    EXPECT_GT(r.maxAbsErrorPercent, 9.9);
    EXPECT_LT(r.maxAbsErrorPercent, 10.1);
    EXPECT_GT(r.maxAbsErrorJnd, 1.0);
    const CharacteristicCurve curve(m);
    const auto lut = pqCorrectionLut(curve, 10, false);
    ASSERT_EQ(lut.size(), 1024u);
    EXPECT_TRUE(std::is_sorted(lut.begin(), lut.end()));
    double worst = 0;
    int compared = 0;
    for (int c = 0; c < 1024; ++c) {
        const double target = pqDecode(pqSignalFromCode(c, 10, false)).cd_m2;
        if (target < curve.black().cd_m2 * 1.01 || target > curve.peak().cd_m2 * 0.99) continue;
        const double got = curve.at(lut[c]).cd_m2;
        // Tolerance: half the local code step, in JND at the eye (ambient 0.1 cd/m²).
        const double step = gsdfIndex({curve.at(std::min(lut[c] + 1, 1023)).cd_m2 + 0.1}).value -
                            gsdfIndex({curve.at(std::max(lut[c] - 1, 0)).cd_m2 + 0.1}).value;
        const double err = std::abs(gsdfIndex({got + 0.1}).value - gsdfIndex({target + 0.1}).value);
        worst = std::max(worst, err / (0.5 * step));
        ++compared;
    }
    EXPECT_GT(compared, 600);
    EXPECT_LE(worst, 1.0 + 1e-6);
    std::cout << "[ figures ] PQ monitor +10 % gain: " << r.maxAbsErrorJnd << " JND max error before; after the LUT every "
              << compared << " in-range codes are within " << worst << " × half a code step\n";
    // The profile carries the LUT and loads back identically.
    const auto p = pqCalibratedProfile("pq-test", "", curve, 10, false, {0.1}, lut, "2026-12-12T10:00:00Z", "x.csv");
    const auto q = parseDisplayProfile(displayProfileToJson(p), "round-trip");
    EXPECT_EQ(displayProfileToJson(q), displayProfileToJson(p));
    EXPECT_EQ(q.spec().calibration->function, "pq");
    EXPECT_EQ(q.kind(), DisplayKind::Pq);
}

TEST(PqTracking, RefusesCodesBeyondTheBitDepth) {
    MeasurementSet m;
    m.origin = "m.csv";
    m.readings = {{0, {0.01}, 2}, {300, {5.0}, 3}};
    try {
        assessPqTracking(m, 8, false, {0});
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("m.csv, line 3: code 300 is beyond the 8-bit maximum 255"), std::string::npos)
            << e.what();
    }
}

// A PQ monitor's readings plateau at its peak above the code that reaches it: refused for display
// calibration, accepted as a clipped top for PQ tracking.
TEST(PqTracking, ClippedTopIsAcceptedOnlyWhenAskedFor) {
    std::string csv = "code,cd_m2\n";
    for (int c = 0; c <= 1023; c += 32) {
        const double t = pqDecode(pqSignalFromCode(c, 10, false)).cd_m2;
        csv += std::to_string(c) + "," + std::to_string(std::clamp(t, 0.005, 1000.0) * (t > 1000 ? (c % 64 ? 1.002 : 0.999) : 1.0)) + "\n";
    }
    csv += "1023,1000.5\n";
    EXPECT_THROW(parseMeasurementsCsv(csv, "pq.csv"), InputError);
    const auto m = parseMeasurementsCsv(csv, "pq.csv", MonotoneRule::AllowClippedTop);
    EXPECT_EQ(m.maxDdl, 1023);
    ASSERT_FALSE(m.clipped.empty());
    EXPECT_EQ(m.clipped.back().ddl, 1023);
    EXPECT_LE(m.readings.back().ddl, 769 + 32);  // 1000 cd/m² is code 769
    const auto r = assessPqTracking(m, 10, false, {0.0});
    EXPECT_EQ(r.points.size(), m.readings.size() + m.clipped.size());
    EXPECT_GE(r.clippedCount, int(m.clipped.size()));
    EXPECT_TRUE(r.pass);
    // A dip that rises again is not a clipped top: still refused.
    EXPECT_THROW(parseMeasurementsCsv("0,0.01\n100,5\n200,50\n300,49.9\n400,300\n", "dip.csv", MonotoneRule::AllowClippedTop),
                 InputError);
}
