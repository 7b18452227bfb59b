#include "hdr/plot/plot.h"

#include "core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace hdrvr {
namespace {

// 5×7 glyphs, one byte per row, the low 5 bits left to right (bit 4 = leftmost column).
struct Glyph {
    char c;
    std::array<std::uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}}, {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}}, {'\'', {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
};

const Glyph* glyphOf(char c) {
    if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
    for (const auto& g : kFont)
        if (g.c == c) return &g;
    return nullptr;
}

class Canvas {
public:
    Canvas(int w, int h) : w_(w), h_(h), px_(size_t(w) * h * 3, 255) {}
    void set(int x, int y, Rgb8 c) {
        if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
        auto* p = &px_[(size_t(y) * w_ + x) * 3];
        p[0] = c.r, p[1] = c.g, p[2] = c.b;
    }
    // Bresenham; `dash` > 0 draws `dash` pixels on, `dash` off.
    void line(int x0, int y0, int x1, int y1, Rgb8 c, int dash = 0, int thick = 1) {
        const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1, dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
        int err = dx + dy, n = 0;
        for (;;) {
            if (dash == 0 || (n / dash) % 2 == 0)
                for (int t = 0; t < thick; ++t) set(x0, y0 + t, c), set(x0 + t, y0, c);
            ++n;
            if (x0 == x1 && y0 == y1) break;
            const int e2 = 2 * err;
            if (e2 >= dy) err += dy, x0 += sx;
            if (e2 <= dx) err += dx, y0 += sy;
        }
    }
    void text(int x, int y, const std::string& s, Rgb8 c) { drawBitmapText(px_, w_, h_, x, y, s, c); }
    std::vector<std::uint8_t> take() { return std::move(px_); }

private:
    int w_, h_;
    std::vector<std::uint8_t> px_;
};

}  // namespace

void drawBitmapText(std::vector<std::uint8_t>& rgb, int width, int height, int x, int y, const std::string& text,
                    Rgb8 colour, int scale) {
    if (rgb.size() < size_t(std::max(width, 0)) * std::max(height, 0) * 3 || scale < 1) return;
    for (char ch : text) {
        if (const Glyph* g = glyphOf(ch))
            for (int r = 0; r < 7 * scale; ++r)
                for (int col = 0; col < 5 * scale; ++col) {
                    const int px = x + col, py = y + r;
                    if (!(g->rows[r / scale] & (0x10 >> (col / scale))) || px < 0 || py < 0 || px >= width || py >= height)
                        continue;
                    auto* p = &rgb[(size_t(py) * width + px) * 3];
                    p[0] = colour.r, p[1] = colour.g, p[2] = colour.b;
                }
        x += 6 * scale;
    }
}

int bitmapTextWidth(const std::string& text, int scale) {
    return text.empty() ? 0 : (6 * int(text.size()) - 1) * scale;
}

namespace {

std::string tickText(double v, double step) {
    char buf[32];
    const int decimals = step >= 1 ? 0 : std::min(6, int(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    std::string s = buf;
    if (s == "-0") s = "0";
    return s;
}

}  // namespace

std::vector<double> niceTicks(double lo, double hi, int target) {
    std::vector<double> out;
    if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
    const double raw = (hi - lo) / std::max(1, target);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
        out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    return out;
}

LinePlot::LinePlot(int width, int height) : w_(width), h_(height) {
    if (width < 64 || height < 48 || width > 4096 || height > 4096)
        throw Error("plot size " + std::to_string(width) + "x" + std::to_string(height) +
                    " is not within 64x48..4096x4096 pixels");
}

void LinePlot::setRange(double x0, double x1, double y0, double y1, bool logY) {
    if (!(x1 > x0) || !(y1 > y0) || (logY && !(y0 > 0)))
        throw Error("plot range x " + std::to_string(x0) + ".." + std::to_string(x1) + ", y " + std::to_string(y0) +
                    ".." + std::to_string(y1) + " is empty (or not positive on a log axis)");
    x0_ = x0, x1_ = x1, y0_ = y0, y1_ = y1, logY_ = logY;
}

void LinePlot::addHorizontal(double y, Rgb8 colour, bool dashed, std::string name) {
    add({{{x0_, y}, {x1_, y}}, colour, true, false, dashed, std::move(name)});
}


void LinePlot::setLogX(bool logX) {
    if (logX && !(x0_ > 0))
        throw Error("plot range x " + std::to_string(x0_) + ".." + std::to_string(x1_) + " is not positive on a log axis");
    logX_ = logX;
}

void LinePlot::setAxisTitles(std::string x, std::string y) {
    xTitle_ = std::move(x);
    yTitle_ = std::move(y);
}

namespace {
// Tick positions of one axis: decades on a log axis, nice steps on a linear one.
std::vector<double> axisTicks(double lo, double hi, bool log) {
    if (!log) return niceTicks(lo, hi);
    std::vector<double> out;
    for (int e = int(std::floor(std::log10(lo))); e <= int(std::ceil(std::log10(hi))); ++e)
        if (const double t = std::pow(10.0, e); t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) out.push_back(t);
    return out;
}
std::string axisTickText(double t, double lo, double hi, bool log) {
    return log ? tickText(t, std::min(1.0, t)) : tickText(t, (hi - lo) / 6);
}
}  // namespace

std::vector<std::uint8_t> LinePlot::render() const {
    Canvas cv(w_, h_);
    const std::vector<double> xt = axisTicks(x0_, x1_, logX_), yt = axisTicks(y0_, y1_, logY_);
    size_t yLabelChars = 1;
    for (double t : yt) yLabelChars = std::max(yLabelChars, axisTickText(t, y0_, y1_, logY_).size());
    const int left = std::max(24, 12 + 6 * int(yLabelChars)), right = w_ - 12;
    const int top = yTitle_.empty() ? 12 : 24, bottom = h_ - (xTitle_.empty() ? 24 : 36);
    const auto map = [](double v, double lo, double hi, bool log) {
        return log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
    };
    const auto px = [&](double x) { return left + int(std::lround(map(x, x0_, x1_, logX_) * (right - left))); };
    const auto py = [&](double y) { return bottom - int(std::lround(map(y, y0_, y1_, logY_) * (bottom - top))); };
    const auto drawable = [&](double x, double y) {
        return std::isfinite(x) && std::isfinite(y) && (!logX_ || x > 0) && (!logY_ || y > 0);
    };
    const Rgb8 axis{0, 0, 0}, grid{225, 225, 225};
    // Bars under the grid lines' ticks, over the background.
    for (const auto& b : bars_)
        for (const auto& bar : b.bars) {
            if (!drawable(bar.x0, bar.top) || !drawable(bar.x1, bar.top)) continue;
            const int xa = std::clamp(px(bar.x0), left, right), xb = std::clamp(px(bar.x1), left, right);
            const int yt0 = std::clamp(py(bar.top), top, bottom);
            for (int y = yt0; y < bottom; ++y)
                for (int x = xa; x < std::max(xa + 1, xb); ++x) cv.set(x, y, b.colour);
        }
    // Grid and ticks.
    for (double t : xt) {
        const int x = px(t);
        cv.line(x, top, x, bottom, grid);
        cv.line(x, bottom, x, bottom + 4, axis);
        const std::string s = axisTickText(t, x0_, x1_, logX_);
        cv.text(x - int(s.size()) * 3, bottom + 8, s, axis);
    }
    for (double t : yt) {
        const int y = py(t);
        cv.line(left, y, right, y, grid);
        cv.line(left - 4, y, left, y, axis);
        const std::string s = axisTickText(t, y0_, y1_, logY_);
        cv.text(left - 7 - int(s.size()) * 6, y - 3, s, axis);
    }
    cv.line(left, top, left, bottom, axis);
    cv.line(left, bottom, right, bottom, axis);
    // Axis titles: x centred under the tick labels, y above the axis (the font does not rotate).
    if (!xTitle_.empty()) cv.text((left + right - bitmapTextWidth(xTitle_)) / 2, bottom + 20, xTitle_, axis);
    if (!yTitle_.empty()) cv.text(std::max(2, left - 3 * int(yTitle_.size())), 8, yTitle_, axis);
    // Series.
    for (const auto& s : series_) {
        bool havePrev = false;
        int qx = 0, qy = 0;
        for (const auto& [x, y] : s.points) {
            if (!drawable(x, y)) {
                havePrev = false;
                continue;
            }
            const int cx = std::clamp(px(x), left, right), cy = std::clamp(py(y), top, bottom);
            if (s.line && havePrev) cv.line(qx, qy, cx, cy, s.colour, s.dashed ? 4 : 0, 2);
            if (s.markers)
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx) cv.set(cx + dx, cy + dy, s.colour);
            qx = cx, qy = cy, havePrev = true;
        }
    }
    // Legend, top right on a white box with a frame, so it stays readable over any curve.
    struct Entry {
        std::string name;
        Rgb8 colour;
        bool dashed, markers, bar;
    };
    std::vector<Entry> legend;
    for (const auto& b : bars_)
        if (!b.name.empty()) legend.push_back({b.name, b.colour, false, false, true});
    for (const auto& s : series_)
        if (!s.name.empty()) legend.push_back({s.name, s.colour, s.dashed, s.markers, false});
    if (!legend.empty()) {
        int textW = 0;
        for (const auto& e : legend) textW = std::max(textW, bitmapTextWidth(e.name));
        const int boxW = textW + 38, boxH = 10 * int(legend.size()) + 6;
        const int bx = std::max(left + 2, right - boxW - 4), by = top + 4;
        for (int y = by; y < by + boxH; ++y)
            for (int x = bx; x < bx + boxW; ++x) cv.set(x, y, {255, 255, 255});
        cv.line(bx, by, bx + boxW - 1, by, axis);
        cv.line(bx, by + boxH - 1, bx + boxW - 1, by + boxH - 1, axis);
        cv.line(bx, by, bx, by + boxH - 1, axis);
        cv.line(bx + boxW - 1, by, bx + boxW - 1, by + boxH - 1, axis);
        for (size_t i = 0; i < legend.size(); ++i) {
            const auto& e = legend[i];
            const int y = by + 4 + 10 * int(i);
            if (e.bar) {
                for (int yy = y; yy < y + 7; ++yy)
                    for (int xx = bx + 4; xx < bx + 24; ++xx) cv.set(xx, yy, e.colour);
            } else {
                cv.line(bx + 4, y + 3, bx + 24, y + 3, e.colour, e.dashed ? 4 : 0, 2);
                if (e.markers)
                    for (int dy = -2; dy <= 2; ++dy)
                        for (int dx = -2; dx <= 2; ++dx) cv.set(bx + 14 + dx, y + 3 + dy, e.colour);
            }
            cv.text(bx + 30, y, e.name, axis);
        }
    }
    return cv.take();
}

}  // namespace hdrvr
