#pragma once
// Small plots drawn into an 8-bit RGB pixel buffer (written as PNG by the caller): the TF over the
// operand histogram, and error-against-time scatter plots for the benchmarks. No text rendering: axes
// and ranges go into the accompanying JSON/CSV.
#include "render/derived_fields.h"
#include "render/transfer_function.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hdrvr {

struct Canvas {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  // width·height·3
    Canvas(int w, int h, std::uint8_t grey = 255);
    void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b);
    void line(double x0, double y0, double x1, double y1, std::uint8_t r, std::uint8_t g, std::uint8_t b);
    void rect(int x0, int y0, int x1, int y1, std::uint8_t r, std::uint8_t g, std::uint8_t b);  // filled, inclusive
};

// Histogram as grey bars (log counts), the level TF as a blue line (0 … level_max on the y axis), the
// context TF (when present, drawn against the gradient histogram's x range) in orange.
Canvas plotTfOverHistogram(const Histogram& h, const TransferFunction& tf, double level_max, int width = 512,
                           int height = 256);

// Scatter of series (x, y) on log-log axes; each series a colour; a dashed horizontal line at `yLine`.
struct PlotSeries {
    std::vector<double> x, y;
    std::uint8_t r = 0, g = 0, b = 0;
};
Canvas plotLogLog(const std::vector<PlotSeries>& series, double yLine, int width = 640, int height = 400);

}  // namespace hdrvr
