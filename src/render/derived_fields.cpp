#include "render/derived_fields.h"

#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace hdrvr {

namespace {

void validate(const Volume& v) {
    for (int d = 0; d < 3; ++d) {
        if (v.dims[d] < 1)
            throw InputError("volume: dimension " + std::to_string(d) + " is " + std::to_string(v.dims[d]) +
                             " voxels; expected at least 1");
        if (!(v.spacing_mm[d] > 0) || !std::isfinite(v.spacing_mm[d]))
            throw InputError("volume: spacing along axis " + std::to_string(d) + " is " +
                             std::to_string(v.spacing_mm[d]) + " mm; expected a finite value > 0 mm");
    }
    if (v.hu.size() != v.voxelCount())
        throw InputError("volume: holds " + std::to_string(v.hu.size()) + " values for " +
                         std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                         std::to_string(v.dims[2]) + " voxels");
    for (size_t i = 0; i < v.hu.size(); ++i)
        if (!(std::abs(v.hu[i]) <= kMaxVolumeValue))
            throw InputError("volume" + (v.description.empty() ? std::string() : " '" + v.description + "'") + ": voxel " +
                             std::to_string(i) + " is " + std::to_string(v.hu[i]) +
                             "; expected a finite value within ±1e12");
}

// Gradient magnitude with a padding mask (empty mask = no padding).
Field gradientWithMask(const Volume& v, const std::vector<std::uint8_t>& mask) {
    Field g;
    g.storage.assign(v.voxelCount(), 0.0f);
    const int nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
    const bool padded = !mask.empty();
    auto empty = [&](size_t idx) { return padded && mask[idx] != 0; };
    const std::array<size_t, 3> stride{1, static_cast<size_t>(nx), static_cast<size_t>(nx) * ny};
    parallelFor(0, nz, [&](std::ptrdiff_t k0, std::ptrdiff_t k1) {
        for (int k = int(k0); k < int(k1); ++k)
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    const size_t idx = v.index(i, j, k);
                    if (empty(idx)) continue;
                    const std::array<int, 3> c{i, j, k};
                    double sum2 = 0;
                    for (int d = 0; d < 3; ++d) {
                        // Neighbours that exist and are not padding; central if both, one-sided if one.
                        const bool lo = c[d] > 0 && !empty(idx - stride[d]);
                        const bool hi = c[d] + 1 < v.dims[d] && !empty(idx + stride[d]);
                        double diff = 0;
                        if (lo && hi)
                            diff = (double(v.hu[idx + stride[d]]) - v.hu[idx - stride[d]]) / (2 * v.spacing_mm[d]);
                        else if (hi)
                            diff = (double(v.hu[idx + stride[d]]) - v.hu[idx]) / v.spacing_mm[d];
                        else if (lo)
                            diff = (double(v.hu[idx]) - v.hu[idx - stride[d]]) / v.spacing_mm[d];
                        sum2 += diff * diff;
                    }
                    g.storage[idx] = static_cast<float>(std::sqrt(sum2));
                }
    });
    g.data = g.storage;
    return g;
}

void rangeOf(Field& f, const std::vector<std::uint8_t>& mask) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t i = 0; i < f.data.size(); ++i) {
        if (!mask.empty() && mask[i]) continue;
        lo = std::min(lo, double(f.data[i]));
        hi = std::max(hi, double(f.data[i]));
    }
    if (lo > hi) lo = hi = 0;
    f.min = lo;
    f.max = hi;
}

}  // namespace

Field gradientMagnitude(const Volume& v) {
    validate(v);
    std::vector<std::uint8_t> mask;
    if (v.padding) {
        mask.resize(v.voxelCount());
        for (size_t i = 0; i < mask.size(); ++i) mask[i] = v.hu[i] == *v.padding;
    }
    Field g = gradientWithMask(v, mask);
    rangeOf(g, mask);
    return g;
}

DerivedFields::DerivedFields(std::shared_ptr<const Volume> volume) : volume_(std::move(volume)) {
    if (!volume_) throw Error("derived fields: no volume");
    validate(*volume_);
    const auto& v = *volume_;
    nonPadding_ = v.voxelCount();
    if (v.padding) {
        paddingMask_.resize(v.voxelCount());
        nonPadding_ = 0;
        for (size_t i = 0; i < v.hu.size(); ++i) {
            paddingMask_[i] = v.hu[i] == *v.padding;
            nonPadding_ += paddingMask_[i] ? 0 : 1;
        }
        if (nonPadding_ == v.voxelCount()) paddingMask_.clear();
    }
}

bool DerivedFields::computed(Operand o) const {
    std::lock_guard lock(mutex_);
    return fields_[static_cast<int>(o)] != nullptr;
}

const Field& DerivedFields::field(Operand o) const {
    std::lock_guard lock(mutex_);
    return fieldLocked(o);
}

const Field& DerivedFields::fieldLocked(Operand o) const {
    auto& slot = fields_[static_cast<int>(o)];
    if (slot) return *slot;
    const auto& v = *volume_;
    auto f = std::make_unique<Field>();
    switch (o) {
        case Operand::Value: {
            f->data = v.hu;  // a view: no copy unless padding must be replaced
            rangeOf(*f, paddingMask_);
            if (!paddingMask_.empty()) {
                f->storage = v.hu;
                for (size_t i = 0; i < f->storage.size(); ++i)
                    if (paddingMask_[i]) f->storage[i] = static_cast<float>(f->min);
                f->data = f->storage;
            }
            break;
        }
        case Operand::Gradient: {
            *f = gradientWithMask(v, paddingMask_);
            rangeOf(*f, paddingMask_);
            break;
        }
        case Operand::Product: {
            const Field& val = fieldLocked(Operand::Value);
            const Field& grad = fieldLocked(Operand::Gradient);
            f->storage.resize(val.data.size());
            for (size_t i = 0; i < f->storage.size(); ++i)
                f->storage[i] = static_cast<float>((double(val.data[i]) - val.min) * grad.data[i]);
            f->data = f->storage;
            rangeOf(*f, paddingMask_);
            break;
        }
    }
    slot = std::move(f);
    return *slot;
}

Histogram DerivedFields::histogram(Operand o, int bins) const {
    if (bins < 1) throw Error("histogram: " + std::to_string(bins) + " bins; expected at least 1");
    const Field& f = field(o);
    Histogram h;
    h.lo = f.min;
    h.hi = f.max > f.min ? f.max : f.min + 1.0;
    h.counts.assign(bins, 0);
    const double scale = bins / (h.hi - h.lo);
    for (size_t i = 0; i < f.data.size(); ++i) {
        if (!paddingMask_.empty() && paddingMask_[i]) continue;
        const int b = std::clamp(static_cast<int>((f.data[i] - h.lo) * scale), 0, bins - 1);
        ++h.counts[b];
        ++h.total;
    }
    return h;
}

const MacroCells& DerivedFields::macroCells(Operand o) const {
    const Field& f = field(o);
    std::lock_guard lock(mutex_);
    auto& slot = cells_[static_cast<int>(o)];
    if (slot) return *slot;
    const auto& v = *volume_;
    auto mc = std::make_unique<MacroCells>();
    const int B = mc->block;
    for (int d = 0; d < 3; ++d) mc->cells[d] = (v.dims[d] + B - 1) / B;
    const size_t n = static_cast<size_t>(mc->cells[0]) * mc->cells[1] * mc->cells[2];
    mc->min.assign(n, std::numeric_limits<float>::infinity());
    mc->max.assign(n, -std::numeric_limits<float>::infinity());
    parallelFor(0, mc->cells[2], [&](std::ptrdiff_t c0, std::ptrdiff_t c1) {
        for (int c = int(c0); c < int(c1); ++c)
            for (int b = 0; b < mc->cells[1]; ++b)
                for (int a = 0; a < mc->cells[0]; ++a) {
                    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
                    const int k0 = std::max(0, c * B - 1), k1 = std::min(v.dims[2] - 1, (c + 1) * B);
                    const int j0 = std::max(0, b * B - 1), j1 = std::min(v.dims[1] - 1, (b + 1) * B);
                    const int i0 = std::max(0, a * B - 1), i1 = std::min(v.dims[0] - 1, (a + 1) * B);
                    for (int k = k0; k <= k1; ++k)
                        for (int j = j0; j <= j1; ++j)
                            for (int i = i0; i <= i1; ++i) {
                                const float x = f.data[v.index(i, j, k)];
                                lo = std::min(lo, x);
                                hi = std::max(hi, x);
                            }
                    mc->min[mc->index(a, b, c)] = lo;
                    mc->max[mc->index(a, b, c)] = hi;
                }
    });
    slot = std::move(mc);
    return *slot;
}

const CellMaxBytes& DerivedFields::cellMaxBytes(Operand o) const {
    const Field& f = field(o);
    std::lock_guard lock(mutex_);
    auto& slot = cellMax_[static_cast<int>(o)];
    if (slot) return *slot;
    const auto& v = *volume_;
    auto cm = std::make_unique<CellMaxBytes>();
    const auto [lo, hi] = std::minmax_element(f.data.begin(), f.data.end());
    cm->lo = lo == f.data.end() ? 0.0f : *lo;
    // Rounding up by one extra step keeps the bound above the float maximum whatever the rounding of
    // the quotient.
    cm->step = lo == f.data.end() || !(*hi > *lo) ? 1.0f : float((double(*hi) - *lo) / 254.0);
    cm->q.assign(f.data.size() + 3, 0);
    const int nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
    parallelFor(0, nz, [&](std::ptrdiff_t k0, std::ptrdiff_t k1) {
        for (int k = int(k0); k < int(k1); ++k)
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    float m = -std::numeric_limits<float>::infinity();
                    for (int dk = 0; dk < 2; ++dk)
                        for (int dj = 0; dj < 2; ++dj)
                            for (int di = 0; di < 2; ++di)
                                m = std::max(m, f.data[v.index(std::min(i + di, nx - 1), std::min(j + dj, ny - 1), std::min(k + dk, nz - 1))]);
                    const double u = std::ceil((double(m) - cm->lo) / cm->step) + 1;
                    cm->q[v.index(i, j, k)] = std::uint8_t(std::clamp(u, 0.0, 255.0));
                }
    });
    slot = std::move(cm);
    return *slot;
}

bool DerivedFields::isPaddingAt(double x, double y, double z) const {
    if (paddingMask_.empty()) return false;
    const auto& v = *volume_;
    const int i = std::clamp(static_cast<int>(std::lround(x)), 0, v.dims[0] - 1);
    const int j = std::clamp(static_cast<int>(std::lround(y)), 0, v.dims[1] - 1);
    const int k = std::clamp(static_cast<int>(std::lround(z)), 0, v.dims[2] - 1);
    return paddingMask_[v.index(i, j, k)] != 0;
}

}  // namespace hdrvr
