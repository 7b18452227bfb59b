#include "render/tf_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hdrvr {

Canvas::Canvas(int w, int h, std::uint8_t grey) : width(w), height(h), rgb(size_t(w) * h * 3, grey) {}

void Canvas::set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const size_t i = (size_t(y) * width + x) * 3;
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
}

void Canvas::line(double x0, double y0, double x1, double y1, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    const int n = static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        set(static_cast<int>(std::lround(x0 + t * (x1 - x0))), static_cast<int>(std::lround(y0 + t * (y1 - y0))), r, g, b);
    }
}

void Canvas::rect(int x0, int y0, int x1, int y1, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    for (int y = std::max(0, y0); y <= std::min(height - 1, y1); ++y)
        for (int x = std::max(0, x0); x <= std::min(width - 1, x1); ++x) set(x, y, r, g, b);
}

Canvas plotTfOverHistogram(const Histogram& h, const TransferFunction& tf, double levelMax, int W, int H) {
    Canvas c(W, H);
    const int m = 4;  // margin
    const double pw = W - 2 * m, ph = H - 2 * m;
    double maxLog = 0;
    for (auto n : h.counts) maxLog = std::max(maxLog, std::log1p(double(n)));
    const double nb = double(h.counts.size());
    for (size_t i = 0; i < h.counts.size() && maxLog > 0; ++i) {
        const int x0 = m + static_cast<int>(pw * double(i) / nb), x1 = m + static_cast<int>(pw * double(i + 1) / nb) - 1;
        const int top = H - m - static_cast<int>(ph * std::log1p(double(h.counts[i])) / maxLog);
        c.rect(x0, top, std::max(x0, x1), H - m - 1, 200, 200, 200);
    }
    c.line(m, H - m, W - m, H - m, 0, 0, 0);
    c.line(m, m, m, H - m, 0, 0, 0);
    auto curve = [&](const PiecewiseLinear& p, double lo, double hi, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
        double px = 0, py = 0;
        for (int i = 0; i <= W - 2 * m; ++i) {
            const double x = lo + (hi - lo) * i / pw;
            const double y = H - m - ph * std::clamp(p(x) / levelMax, 0.0, 1.0);
            if (i > 0) {
                c.line(px, py, m + i, y, r, g, b);
                c.line(px, py - 1, m + i, y - 1, r, g, b);
            }
            px = m + i;
            py = y;
        }
    };
    curve(tf.level, h.lo, h.hi, 20, 60, 220);
    return c;
}

Canvas plotLogLog(const std::vector<PlotSeries>& series, double yLine, int W, int H) {
    Canvas c(W, H);
    double xmin = std::numeric_limits<double>::infinity(), xmax = 0, ymin = xmin, ymax = 0;
    for (const auto& s : series)
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (s.x[i] <= 0 || s.y[i] <= 0 || !std::isfinite(s.y[i])) continue;
            xmin = std::min(xmin, s.x[i]);
            xmax = std::max(xmax, s.x[i]);
            ymin = std::min(ymin, s.y[i]);
            ymax = std::max(ymax, s.y[i]);
        }
    if (yLine > 0) {
        ymin = std::min(ymin, yLine);
        ymax = std::max(ymax, yLine);
    }
    if (!(xmax > xmin)) xmax = xmin * 10 + 1;
    if (!(ymax > ymin)) ymax = ymin * 10 + 1;
    const double lx0 = std::log10(xmin) - 0.1, lx1 = std::log10(xmax) + 0.1;
    const double ly0 = std::log10(ymin) - 0.1, ly1 = std::log10(ymax) + 0.1;
    const int m = 10;
    auto X = [&](double x) { return m + (W - 2 * m) * (std::log10(x) - lx0) / (lx1 - lx0); };
    auto Y = [&](double y) { return H - m - (H - 2 * m) * (std::log10(y) - ly0) / (ly1 - ly0); };
    // Decade grid.
    for (int e = int(std::floor(lx0)); e <= int(std::ceil(lx1)); ++e)
        if (double x = std::pow(10.0, e); x >= std::pow(10.0, lx0) && x <= std::pow(10.0, lx1))
            c.line(X(x), m, X(x), H - m, 225, 225, 225);
    for (int e = int(std::floor(ly0)); e <= int(std::ceil(ly1)); ++e)
        if (double y = std::pow(10.0, e); y >= std::pow(10.0, ly0) && y <= std::pow(10.0, ly1))
            c.line(m, Y(y), W - m, Y(y), 225, 225, 225);
    c.line(m, H - m, W - m, H - m, 0, 0, 0);
    c.line(m, m, m, H - m, 0, 0, 0);
    if (yLine > 0)
        for (int x = m; x < W - m; x += 8) c.line(x, Y(yLine), x + 4, Y(yLine), 220, 0, 0);
    for (const auto& s : series)
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (s.x[i] <= 0 || s.y[i] <= 0 || !std::isfinite(s.y[i])) continue;
            const int px = static_cast<int>(X(s.x[i])), py = static_cast<int>(Y(s.y[i]));
            c.rect(px - 2, py - 2, px + 2, py + 2, s.r, s.g, s.b);
            if (i > 0 && s.x[i - 1] > 0 && s.y[i - 1] > 0) c.line(X(s.x[i - 1]), Y(s.y[i - 1]), px, py, s.r, s.g, s.b);
        }
    return c;
}

}  // namespace hdrvr
