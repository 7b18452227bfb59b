#pragma once
// The render layer's report plots, drawn by the one plot module (hdr/plot.h): the TF over the
// operand's histogram (render's tf_histogram.png) and JND error against run time for the benchmarks.
#include "hdr/plot/plot.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"

#include <string>
#include <vector>

namespace hdrvr {

// The level TF as a blue line (JND above the display's black, 0 … level_max) over the operand's
// histogram as grey bars (log counts, scaled to the plot's height); the x axis titled with the
// operand and `valueUnit` (the volume's unit: "HU" for CT, else the stored unit). Throws Error for a
// size outside LinePlot's range.
LinePlot plotTfOverHistogram(const Histogram& h, const TransferFunction& tf, double level_max,
                             const std::string& valueUnit = "HU", int width = 640, int height = 320);

// The x axis title of a TF over `operand`, with its unit: "VALUE (HU)", "GRADIENT MAGNITUDE (HU/MM)", …
std::string operandAxisTitle(Operand operand, const std::string& valueUnit);

// Error against run time on log-log axes: each series' points are (seconds, JND), drawn with markers
// and named in the legend; a dashed red line marks `targetJnd`. Non-positive points are left out.
LinePlot plotErrorAgainstTime(std::vector<PlotSeries> series, double targetJnd, const std::string& timeTitle,
                              const std::string& errorTitle, int width = 720, int height = 440);

}  // namespace hdrvr
