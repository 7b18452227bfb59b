#pragma once
// The cubic march in SIMD: per run of voxel cells the macro walk finds on a ray (march_cubic.h), a
// walk lists the run's cells several at a time — each axis's plane crossings side by side, in no
// particular order (the cells' integrals are added, their maxima compared), those whose byte puts
// them below the TF's first non-zero node (DVR, sums) or the ray's maximum so far (max) left out —
// and a kernel takes each batch of them, one cell per lane: corners read, cubic built, then for DVR
// and sums sub-pieces pre-integrated as the scalar march does (AVX-512: the inner points of cells of
// several sub-pieces in lanes that refill from a queue; AVX2: in lockstep), for max the cubic's
// maximum, and where that beats the bound, the split march's samples in the cell (one lane at a
// time: few cells get there). Variants built for AVX2 and AVX-512 in translation units of their own
// (cubic_batch_avx2.cpp, cubic_batch_avx512.cpp) and picked at start-up by what the CPU supports;
// the scalar march stays the reference each is tested against. This header declares plain data only
// (no default member initializers either: they make constructors): it is read by code built for
// three instruction sets, and an inline function here could be emitted for one and linked into the
// others.
#include <cstdint>

namespace hdrvr::cpu {

// Cells per batch (AVX-512 lanes refill from them: fewer idle at its end). Bench render, lossless
// DVR: 64, 128, 256 cells: CT head 83–85, 80–82, 81 ms (VTK 79–83 in the same runs); at 256 the
// phantom 62 → 59, the 512×512×400 series 167 → 158.
constexpr int kCubicBatch = 256;

// The most sub-pieces one cell piece is pre-integrated in (beyond them the piece's error is taken
// as it is). The CT head never needs 8; noise of ±1000 between neighbouring voxels needs up to 32 to
// stay within 0.5 JND p99 of the fine march.
constexpr int kMaxSubPieces = 32;

// What the kernel reads, bound once per render: the operand, the σ (DVR) or emission (sum)
// antiderivative table (IntegralTable), the operand range outside which the TF is zero.
struct CubicBatchTables {
    const float* d;
    std::int32_t ox, oy, oz;  // offsets to the upper corners
    std::int32_t nTop[3];     // per axis n − 1: the last cell index (the high margin)
    std::int32_t base[3];     // per axis the last valid lower corner, max(0, n − 2)
    float nzLo, nzHi;
    const double* F;  // the antiderivative at the nodes
    const float* q;   // the integrand at the nodes
    const float* qPairs;  // (q[i], q[i + 1]) side by side: one 8-byte gather reads both
    double x0, dx, invDx, lastNode;  // lastNode = nodes − 1
    double xLast;                    // x0 + dx · lastNode
    double F0, q0, FLast, qLast;     // the first and last nodes' F and q
    double slopeNoise;               // how far two node intervals' slopes can differ by q's float rounding alone
    std::int32_t stride[3];          // per axis the distance between neighbouring voxels (1, nx, nx·ny)
    // Per voxel cell an upper bound of its corners in one byte (CellMaxBytes, whose 3 spare bytes
    // at the end let a 4-byte read start at any cell); a cell whose byte is below `cellMaxNeeded`
    // lies below nzLo: the walk leaves it out before any corner is read (0: no cell is, and the
    // bytes are not read).
    const std::uint8_t* cellMax;
    std::int32_t cellMaxNeeded;
    float cellMaxLo, cellMaxStep;  // max: CellMaxBytes's lo and step (its `below`)
};

// The ray in voxel coordinates: o + t·dv, t in mm.
struct CubicRay {
    double o[3], dv[3];
};

// One batch: per cell its lower corner (from d), where the piece starts and its length (mm of ray
// parameter), and the cell's index per axis (−1 and n − 1: the margins; march_cubic.h,
// walkVoxelCells).
struct CubicBatch {
    int n;
    std::int32_t off[kCubicBatch];
    double t[kCubicBatch], L[kCubicBatch];
    std::int32_t ix[kCubicBatch], iy[kCubicBatch], iz[kCubicBatch];
};

struct CubicBatchResult {
    double integral;      // Σ over the cells of ∫ q ds (DVR: optical depth; sum: line integral)
    std::uint32_t cells;  // cells with something to integrate (the scalar march's pieces)
};

// `tol`: the largest distance of a sub-piece's cubic from its chord (operand units), as the scalar
// march's (its DVR tolerance at the batch's first cell).
using CubicBatchKernel = CubicBatchResult (*)(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, double tol);

// One ray's batched march so far: what its batches integrated, and how the next are integrated.
struct CubicMarch {
    double acc;            // Σ of the integrals (DVR: optical depth; sum: line integral)
    std::uint64_t cells;   // cells with something to integrate
    double tol;            // the sub-piece tolerance (DVR: in front of any optical depth)
    double tauStop;        // DVR: the march stops once acc exceeds it (∞: never)
    int dvr;               // 1: the tolerance grows with the optical depth in front, as the scalar march's
    // Max (max = 1) instead: the cells' maximum (the cubic's exact one, or with h > 0 the split step
    // march's samples at step h over the ray's [t0, t1]: march_cubic.h), the ray's so far (−∞: none)
    // and whether a sample was taken; the bound a cell must beat (the maximum or the guess) and the
    // byte of it a cell's CellMaxBytes entry must reach to be listed. (DVR and sums: t.cellMaxNeeded.)
    int max;
    double maxX;
    int hit;
    float bound;
    std::int32_t need;
    double t0, t1, h;
};
// The voxel cells the ray crosses over [ta, tb) — walkVoxelCells's (march_cubic.h), in SIMD and in no
// particular order (DVR and the sums add the cells' integrals: the order does not matter) — appended
// to b, each batch integrated into m once it is full; true once DVR's optical depth passes tauStop.
using CubicRunCells = bool (*)(const CubicBatchTables& t, const CubicRay& r, double ta, double tb, CubicBatch& b, CubicMarch& m);
// The cells left in b, integrated into m.
using CubicFinishCells = void (*)(const CubicBatchTables& t, const CubicRay& r, CubicBatch& b, CubicMarch& m);
struct CubicWalkKernel {
    CubicRunCells cells;
    CubicFinishCells finish;
};

enum class SimdLevel { Scalar = 0, Avx2 = 1, Avx512 = 2 };

// Whether this CPU (and build) can run `level`'s kernel.
bool simdLevelSupported(SimdLevel level);
// The level renders use: the best supported, or lower where HDRVR_SIMD (scalar, avx2, avx512) says
// so at start-up, or what forceSimdLevel set.
SimdLevel activeSimdLevel();
// For tests and benchmarks: renders from now on use `level` (throws hdrvr::Error where it is not
// supported). Not for use while a render runs.
void forceSimdLevel(SimdLevel level);
const char* simdLevelName(SimdLevel level);
// The kernels of `level`; null for Scalar (the scalar march is not batched). Renders take the walk,
// which integrates its batches with the batch kernel; the batch kernel alone is for its tests.
CubicBatchKernel cubicBatchKernel(SimdLevel level);
CubicWalkKernel cubicWalkKernel(SimdLevel level);

// Defined in the variants' translation units.
CubicBatchResult cubicBatchAvx2(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, double tol);
CubicBatchResult cubicBatchAvx512(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, double tol);
bool cubicCellsAvx2(const CubicBatchTables& t, const CubicRay& r, double ta, double tb, CubicBatch& b, CubicMarch& m);
bool cubicCellsAvx512(const CubicBatchTables& t, const CubicRay& r, double ta, double tb, CubicBatch& b, CubicMarch& m);
void cubicFinishAvx2(const CubicBatchTables& t, const CubicRay& r, CubicBatch& b, CubicMarch& m);
void cubicFinishAvx512(const CubicBatchTables& t, const CubicRay& r, CubicBatch& b, CubicMarch& m);

}  // namespace hdrvr::cpu
