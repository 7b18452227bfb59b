#pragma once
// Derived fields of a volume, computed on first use and cached (DESIGN.md "work that a scene does
// not need is not done"): the value field the renderer samples, the gradient magnitude and the
// value×gradient product, their histograms and min/max macro cells for empty-space skipping.
//
// Padding voxels (Volume::padding) are empty: they are left out of every range and histogram; in the
// value field they hold the lowest non-padding value (so trilinear interpolation next to them does not
// ramp down to e.g. −2000 HU), their gradient and product are 0, and the renderer treats a sample whose
// nearest voxel is padding as empty (isPaddingAt).
#include "render/operators.h"
#include "core/volume.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

namespace hdrvr {

struct Field {
    // One value per voxel, Volume::index order. The value field of a volume without padding is a view
    // of Volume::hu (no copy); everything else lives in `storage`.
    std::span<const float> data;
    std::vector<float> storage;
    double min = 0, max = 0;  // over non-padding voxels; 0, 0 when there are none

    Field() = default;
    Field(Field&&) = default;             // moving a vector keeps its buffer: the view stays valid
    Field& operator=(Field&&) = default;
    Field(const Field&) = delete;         // a copy would view the original's storage
    Field& operator=(const Field&) = delete;
    size_t ownedBytes() const { return storage.size() * sizeof(float); }
};

struct Histogram {
    double lo = 0, hi = 0;                // range covered: bin i is [lo + i·w, lo + (i+1)·w), the last closed
    std::vector<std::uint64_t> counts;
    std::uint64_t total = 0;
    double binWidth() const { return counts.empty() ? 0.0 : (hi - lo) / double(counts.size()); }
};

// Min/max of a field over blocks of `block`³ voxels, each widened by one voxel on every side so that
// any trilinear sample whose position lies in the block's cell range [b·B − 0.5, (b+1)·B − 0.5) is
// bounded by the block's min/max.
struct MacroCells {
    int block = 8;
    std::array<int, 3> cells{0, 0, 0};
    std::vector<float> min, max;
    size_t index(int a, int b, int c) const { return (static_cast<size_t>(c) * cells[1] + b) * cells[0] + a; }
};

// Per voxel cell (the cube between eight neighbouring voxel centres, indexed by its lower corner as
// the volume's voxels are; along an axis of one voxel, or at the last voxel, the cell is the
// clamped one trilinear sampling reads), an upper bound of its corners' maximum in one byte:
// value ≤ lo + q·step. A quarter of the float field's memory and bandwidth, for marches that test
// cells one by one (the cubic march: max against its bound, DVR and sums against the TF's first
// non-zero node).
struct CellMaxBytes {
    float lo = 0, step = 1;
    std::vector<std::uint8_t> q;  // per voxel, then 3 spare bytes (0): a SIMD gather reads 4 bytes at any cell
    // The largest byte whose bound is ≤ `bound` (−1: none): a cell with q ≤ it cannot exceed `bound`.
    int below(float bound) const {
        if (!(bound >= lo)) return -1;
        const double u = std::floor((double(bound) - lo) / step);
        return u >= 255 ? 255 : int(u);
    }
};

// Central differences in mm (one-sided at the volume border and next to padding; 0 along an axis of
// one voxel). Direction cosines are orthonormal, so the magnitude depends on the spacing only.
Field gradientMagnitude(const Volume& v);

class DerivedFields {
public:
    // Throws InputError when the volume's dims/spacing/values are inconsistent (sizes, spacing ≤ 0,
    // non-finite values).
    explicit DerivedFields(std::shared_ptr<const Volume> volume);

    const Volume& volume() const { return *volume_; }
    // The field an operand samples; computed on the first call, then cached. Thread-safe.
    const Field& field(Operand o) const;
    bool computed(Operand o) const;  // whether field(o) has been computed already (for tests/reports)
    // Histogram of the operand over non-padding voxels, `bins` bins over [min, max] (a zero-width
    // range becomes [min, min + 1]).
    Histogram histogram(Operand o, int bins = 256) const;
    const MacroCells& macroCells(Operand o) const;
    const CellMaxBytes& cellMaxBytes(Operand o) const;  // computed on the first call, then cached

    bool hasPadding() const { return !paddingMask_.empty(); }
    // Whether the voxel nearest to voxel coordinates (x, y, z) is padding. Coordinates are clamped.
    bool isPaddingAt(double x, double y, double z) const;
    const std::vector<std::uint8_t>& paddingMask() const { return paddingMask_; }
    size_t nonPaddingCount() const { return nonPadding_; }

private:
    std::shared_ptr<const Volume> volume_;
    std::vector<std::uint8_t> paddingMask_;
    size_t nonPadding_ = 0;
    mutable std::mutex mutex_;
    mutable std::array<std::unique_ptr<Field>, 3> fields_;
    mutable std::array<std::unique_ptr<MacroCells>, 3> cells_;
    mutable std::array<std::unique_ptr<CellMaxBytes>, 3> cellMax_;
    const Field& fieldLocked(Operand o) const;
};

}  // namespace hdrvr
