#pragma once
// The one plot rasterizer for reports (conformance charts, the TF over its histogram, the benchmarks'
// error against run time): axes with ticks and tick labels, axis titles with units, linear or log
// axes, lines, markers, bars, reference lines and a legend, in a built-in 5×7 bitmap font, into an
// 8-bit RGB pixel buffer. Standard library only; image_io.h writes the buffer as PNG.
#include <cstdint>
#include <string>
#include <vector>

namespace hdrvr {

struct Rgb8 {
    std::uint8_t r = 0, g = 0, b = 0;
};

struct PlotSeries {
    std::vector<std::pair<double, double>> points;  // data coordinates
    Rgb8 colour;
    bool line = true;     // join the points
    bool markers = false; // a small square on each point
    bool dashed = false;
    std::string name;     // legend entry; empty: not in the legend
};

// Vertical bars from the bottom of the plot to `top`, one per [x0, x1) interval (histograms).
struct PlotBars {
    struct Bar {
        double x0, x1, top;
    };
    std::vector<Bar> bars;
    Rgb8 colour;
    std::string name;  // legend entry
};

class LinePlot {
public:
    // Throws Error when the size is not within 64x48..4096x4096 pixels.
    LinePlot(int width, int height);

    // The data window. logY: y axis in log10 (values <= 0 are not drawn). Throws Error when x0 >= x1,
    // y0 >= y1, or logY with y0 <= 0.
    void setRange(double x0, double x1, double y0, double y1, bool logY = false);
    // log10 x axis (values <= 0 are not drawn). Throws Error when the x range is not positive.
    void setLogX(bool logX);
    // Axis titles with their units, e.g. "CPU TIME (S)", "P99 ERROR (JND)".
    void setAxisTitles(std::string x, std::string y);
    void add(PlotSeries s) { series_.push_back(std::move(s)); }
    void add(PlotBars b) { bars_.push_back(std::move(b)); }
    void addHorizontal(double y, Rgb8 colour, bool dashed = true, std::string name = {});

    // RGB, row-major, width·height·3 bytes.
    std::vector<std::uint8_t> render() const;
    int width() const { return w_; }
    int height() const { return h_; }

private:
    int w_, h_;
    double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
    bool logX_ = false, logY_ = false;
    std::string xTitle_, yTitle_;
    std::vector<PlotSeries> series_;
    std::vector<PlotBars> bars_;
};

// The plots' 5×7 bitmap font, for labels burnt into other report images (slice orientation letters):
// draws `text` (digits, letters — lower case as upper case —, space and . , - + % / : ' ( ) =;
// other characters are blanks) with its top-left corner at (x, y), each font pixel
// as a scale×scale block, into an 8-bit RGB buffer of width·height·3 bytes; pixels outside are skipped.
void drawBitmapText(std::vector<std::uint8_t>& rgb, int width, int height, int x, int y, const std::string& text,
                    Rgb8 colour, int scale = 1);
// Width and height in pixels of `text` drawn at `scale` (6·scale per character less the last gap; 7·scale).
int bitmapTextWidth(const std::string& text, int scale = 1);
inline int bitmapTextHeight(int scale = 1) { return 7 * scale; }

// "Nice" tick positions (1, 2, 5 × 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace hdrvr
