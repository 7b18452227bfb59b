#pragma once
// A plain float image, row-major, `channels` interleaved values per pixel. Luminance images hold one
// channel in cd/m²; chroma, when present, travels as separate images (a*, b*).
#include "core/error.h"

#include <cstddef>
#include <string>
#include <vector>

namespace hdrvr {

template <typename T>
struct ImageOf {
    int width = 0, height = 0, channels = 1;
    std::vector<T> data;

    ImageOf() = default;
    ImageOf(int w, int h, int c = 1, T fill = T{}) : width(w), height(h), channels(c) {
        // 1 Gi pixels is far beyond any display; a request above it is an error upstream.
        if (w < 0 || h < 0 || c < 1 || static_cast<double>(w) * h * c > double(1u << 30))
            throw Error("image size " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                        std::to_string(c) + " is not within 0..2^30 values");
        data.assign(static_cast<size_t>(w) * h * c, fill);
    }
    size_t pixels() const { return static_cast<size_t>(width) * height; }
    bool empty() const { return data.empty(); }
    T& at(int x, int y, int ch = 0) { return data[(static_cast<size_t>(y) * width + x) * channels + ch]; }
    const T& at(int x, int y, int ch = 0) const {
        return data[(static_cast<size_t>(y) * width + x) * channels + ch];
    }
};

using Image = ImageOf<float>;

}  // namespace hdrvr
