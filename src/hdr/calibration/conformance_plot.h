#pragma once
// The two conformance charts of a calibration report, as plots (plot.h):
//  - response: luminance at the eye (log axis) against input level — the GSDF target curve (black,
//    dashed), the measured readings (blue) and, when given, the predicted calibrated response (green);
//  - deviation: contrast-response deviation in % per step, against the step's JND index (mid-point),
//    with the class tolerance (±10 % / ±20 %, red dashed) — measured (blue), predicted (green).
#include "hdr/calibration/conformance.h"
#include "hdr/plot/plot.h"
#include "hdr/calibration/pq_calibration.h"

namespace hdrvr {

LinePlot conformanceResponsePlot(const ConformanceReport& measured, const ConformanceReport* predicted = nullptr,
                                 int width = 720, int height = 480);
LinePlot conformanceDeviationPlot(const ConformanceReport& measured, const ConformanceReport* predicted = nullptr,
                                  int width = 720, int height = 480);

// PQ tracking: luminance (log) against code value — the ST 2084 target (black, dashed), the
// measured readings (blue) and, when given, the response through the correction LUT (green).
LinePlot pqTrackingPlot(const PqTrackingReport& measured, const PqTrackingReport* corrected = nullptr, int width = 720,
                        int height = 480);

}  // namespace hdrvr
