#pragma once
// The two conformance charts of a calibration report, as plots (plot.h):
//  - response: luminance at the eye (log axis) against input level — the GSDF target curve (black,
//    dashed), the measured readings (blue) and, when given, the predicted calibrated response (green);
//  - deviation: contrast-response deviation in % per step, against the step's JND index (mid-point),
//    with the class tolerance (±10 % / ±20 %, red dashed) — measured (blue), predicted (green).
#include "hdr/conformance.h"
#include "hdr/plot.h"

namespace hdrvr {

LinePlot conformanceResponsePlot(const ConformanceReport& measured, const ConformanceReport* predicted = nullptr,
                                 int width = 720, int height = 480);
LinePlot conformanceDeviationPlot(const ConformanceReport& measured, const ConformanceReport* predicted = nullptr,
                                  int width = 720, int height = 480);

}  // namespace hdrvr
