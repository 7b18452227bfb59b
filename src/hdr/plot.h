#pragma once
// A small line-plot rasterizer for reports (conformance charts): axes with ticks and numeric tick
// labels in a built-in 5×7 bitmap font, lines, markers and reference lines, into an 8-bit RGB pixel
// buffer. Standard library only; image_io.h writes the buffer as PNG.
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
};

class LinePlot {
public:
    // Throws Error when the size is not within 64x48..4096x4096 pixels.
    LinePlot(int width, int height);

    // The data window. logY: y axis in log10 (values <= 0 are not drawn). Throws Error when x0 >= x1,
    // y0 >= y1, or logY with y0 <= 0.
    void setRange(double x0, double x1, double y0, double y1, bool logY = false);
    void add(PlotSeries s) { series_.push_back(std::move(s)); }
    void addHorizontal(double y, Rgb8 colour, bool dashed = true);
    // A short text (digits, upper-case letters, space and . - + % / : ' ( ) =) drawn top-left of the
    // plot area; characters outside the font are drawn as blanks.
    void addLabel(const std::string& text, Rgb8 colour);

    // RGB, row-major, width·height·3 bytes.
    std::vector<std::uint8_t> render() const;
    int width() const { return w_; }
    int height() const { return h_; }

private:
    int w_, h_;
    double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
    bool logY_ = false;
    std::vector<PlotSeries> series_;
    std::vector<std::pair<std::string, Rgb8>> labels_;
};

// The plots' 5×7 bitmap font, for labels burnt into other report images (slice orientation letters):
// draws `text` (the characters addLabel accepts) with its top-left corner at (x, y), each font pixel
// as a scale×scale block, into an 8-bit RGB buffer of width·height·3 bytes; pixels outside are skipped.
void drawBitmapText(std::vector<std::uint8_t>& rgb, int width, int height, int x, int y, const std::string& text,
                    Rgb8 colour, int scale = 1);
// Width and height in pixels of `text` drawn at `scale` (6·scale per character less the last gap; 7·scale).
int bitmapTextWidth(const std::string& text, int scale = 1);
inline int bitmapTextHeight(int scale = 1) { return 7 * scale; }

// "Nice" tick positions (1, 2, 5 × 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace hdrvr
