#include "render/cpu/cpu_raycaster.h"

#include "core/error.h"
#include "core/parallel.h"
#include "render/cpu/scene.h"
#include "render/cpu/skip_tables.h"
#include "render/cpu/tile_caster.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>

namespace hdrvr {

RenderResult CpuRaycaster::render(const DerivedFields& fields, const RenderTables& t, const Camera& camera,
                                  const RenderSettings& s) {
    checkRenderSettings(s, camera, fields.volume());
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpuStart = std::clock();
    const Volume& vol = fields.volume();
    const CameraRig rig(camera, vol);

    const bool isSum = t.kind == OperatorKind::Sum, isMax = t.kind == OperatorKind::Max;
    cpu::Scene S;
    S.fields = &fields;
    S.t = &t;
    S.vol = &vol;
    S.rig = &rig;
    S.shading = s.shading.enabled && !isMax;
    S.context = t.context && !isMax;
    S.chroma = t.chroma;
    S.pad = fields.hasPadding();
    S.sh = s.shading;
    S.cuts = cutHalfSpaces(s.cuts, rig.forward());
    const bool preint = s.preintegrate && !isMax && !S.context;

    const cpu::Grid g(fields.field(t.operand), vol);
    S.g = &g;
    std::optional<cpu::Grid> valueGrid, gradGrid;
    if (S.shading) S.gv = &valueGrid.emplace(fields.field(Operand::Value), vol);
    if (S.context) S.gg = &gradGrid.emplace(fields.field(Operand::Gradient), vol);
    ShadeTable shade;
    if (S.shading) shade.build(t, s.shading.limit_jnd);
    S.shade = &shade;

    const double minSpacing = std::min({vol.spacing_mm[0], vol.spacing_mm[1], vol.spacing_mm[2]});
    S.h = s.step_voxels * minSpacing;
    S.eps = s.early_termination;
    S.tauStop = S.eps > 0 ? -std::log(S.eps) : std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d) S.inv[d] = 1.0 / vol.spacing_mm[d];

    // Macro cells: per cell "nothing to integrate" (DVR/sum) or the cell max (max).
    std::vector<std::uint8_t> emptyDist;
    if (s.empty_space_skipping) cpu::bindSkipTables(S, fields, t, emptyDist);

    // Steps of a quarter cell or more: finding each midpoint's cell is cheaper than walking the cells.
    // (Measured on the CT head at 512²: at 2 voxels 15–30 % faster, at 1.5 even, at 1 voxel slower.)
    const auto stepMarchAt = [&](double stepVoxels) {
        return S.mc && std::has_single_bit(unsigned(S.mc->block)) && stepVoxels >= 0.25 * S.mc->block;
    };
    S.stepMarch = stepMarchAt(s.step_voxels);

    S.cubic = s.cubic_cells && S.mc;
    S.cubicMaxStep = S.cubic && isMax ? s.cubic_max_step_voxels * minSpacing : 0;
    // Two TF nodes: a sub-piece whose cubic stays that close to its chord crosses the TF's table
    // within two nodes of where the chord puts it, and the first- and second-order terms of that
    // distance are integrated (march_cubic.h, subPiece). Bench render's lossless search, worst p99 /
    // max JND against the converged render (the 512×512×400 phantom with the automatic DVR TF binds):
    // ¼ node without the terms 0.54 / 2.0; with the first only, 1 node 0.47 / 1.6 and 2 nodes
    // 1.01 / 3.1; with both, 2 nodes 0.70 / 3.1 (4 nodes 1.68 / 7.9). The CT head at 2 nodes with
    // both 0.042 / 2.4; the phantom and the head 4–6 % faster than at 1 node with the first only.
    S.cubicDeviation = 2 * t.quantity.dx;
    if (S.cubic && !isMax && !t.quantity_integral.q.empty()) {
        // Each node's q is a float, off by up to half an ulp: two neighbouring intervals' slopes can
        // differ by 4 half-ulps over a node without the TF bending (twice that, for a margin).
        float qMax = 0;
        for (float q : t.quantity_integral.q) qMax = std::max(qMax, std::abs(q));
        S.cubicTables.slopeNoise = std::ldexp(double(qMax), -21) / t.quantity_integral.dx;
    }
    // Per macro cell the integrand where it is constant over the cell's whole value range (its
    // voxels and their neighbours: every sample in it; the table is linear between nodes, so all the
    // nodes the range touches are equal), else −1: the cubic march takes q·length there without
    // walking its voxel cells. Homogeneous tissue: 24 % of the built-in phantom's macro cells, 32 % of
    // the 512×512×400 series', none of the CT head's with its TF (its flat ones are all air).
    std::vector<float> macroFlat;
    if (S.cubic && !isMax && S.mc && t.quantity_integral.q.size() >= 2) {
        const IntegralTable& Q = t.quantity_integral;
        // Per node the last node of the run of equal integrands it lies in.
        std::vector<size_t> flatEnd(Q.q.size());
        flatEnd.back() = Q.q.size() - 1;
        for (size_t i = Q.q.size() - 1; i-- > 0;) flatEnd[i] = Q.q[i] == Q.q[i + 1] ? flatEnd[i + 1] : i;
        const double last = double(Q.q.size() - 1);
        macroFlat.assign(S.mc->min.size(), -1.0f);
        for (size_t c = 0; c < macroFlat.size(); ++c) {
            const double i0 = std::clamp(std::floor((double(S.mc->min[c]) - Q.x0) / Q.dx), 0.0, last);
            const double i1 = std::min(std::ceil((double(S.mc->max[c]) - Q.x0) / Q.dx), last);
            if (i1 <= double(flatEnd[size_t(i0)]) && Q.q[size_t(i0)] > 0) macroFlat[c] = Q.q[size_t(i0)];
        }
        S.macroFlat = macroFlat.data();
    }
    std::vector<float> qPairs;
    // The batched SIMD march where the CPU has it and the operand's offsets fit its 32-bit indices.
    if (S.cubic && (isMax || t.quantity_integral.F.size() >= 2) && fields.volume().voxelCount() + g.oz + g.oy + g.ox < (size_t(1) << 31)) {
        S.cubicWalk = cpu::cubicWalkKernel(cpu::activeSimdLevel());
        cpu::CubicBatchTables& b = S.cubicTables;
        b.d = g.d;
        b.ox = std::int32_t(g.ox);
        b.oy = std::int32_t(g.oy);
        b.oz = std::int32_t(g.oz);
        b.stride[0] = 1;
        b.stride[1] = std::int32_t(g.sy);
        b.stride[2] = std::int32_t(g.sz);
        for (int d = 0; d < 3; ++d) {
            b.nTop[d] = vol.dims[d] - 1;
            b.base[d] = std::max(0, vol.dims[d] - 2);
        }
    }
    if (S.cubicWalk.cells && isMax) {
        const CellMaxBytes& cmb = fields.cellMaxBytes(t.operand);
        S.cubicTables.cellMax = cmb.q.data();
        S.cubicTables.cellMaxLo = cmb.lo;
        S.cubicTables.cellMaxStep = cmb.step;
    } else if (S.cubicWalk.cells) {
        const IntegralTable& Q = t.quantity_integral;
        cpu::CubicBatchTables& b = S.cubicTables;
        b.F = Q.F.data();
        b.q = Q.q.data();
        qPairs.resize(2 * (Q.q.size() - 1));
        for (size_t i = 0; i + 1 < Q.q.size(); ++i) {
            qPairs[2 * i] = Q.q[i];
            qPairs[2 * i + 1] = Q.q[i + 1];
        }
        b.qPairs = qPairs.data();
        b.x0 = Q.x0;
        b.dx = Q.dx;
        b.invDx = 1.0 / Q.dx;
        b.lastNode = double(Q.F.size() - 1);
        b.xLast = Q.x0 + Q.dx * b.lastNode;
        b.F0 = Q.F.front();
        b.q0 = Q.q.front();
        b.FLast = Q.F.back();
        b.qLast = Q.q.back();
    }
    std::optional<cpu::Scene> prepass;
    if (S.cubic && isMax) {
        S.cellMax = &fields.cellMaxBytes(t.operand);
        // The quick march before the cubic one, at 4 voxels whatever the step (it only raises the
        // bound; measured on the CT head: 1, 2 and 4 voxels within 15 %, 4 a little the fastest; at 8 its
        // maxima are too low a bound).
        prepass.emplace(S);
        prepass->h = cpu::kCubicPrepassVoxels * minSpacing;
        prepass->stepMarch = stepMarchAt(cpu::kCubicPrepassVoxels);
        S.prepass = &*prepass;
    }
    {
        const Table1D& q = t.quantity;
        size_t a = 0, b = q.y.size();
        while (a < q.y.size() && !(q.y[a] > 0)) ++a;
        while (b > a && !(q.y[b - 1] > 0)) --b;
        // One node either side: the table interpolates linearly between nodes.
        S.nonzeroLo = a >= q.y.size() ? std::numeric_limits<float>::infinity() : float(q.x0 + q.dx * (double(a) - 1));
        S.nonzeroHi = b == 0 ? -std::numeric_limits<float>::infinity() : float(q.x0 + q.dx * double(b));
        if (a == 0) S.nonzeroLo = -std::numeric_limits<float>::infinity();
        if (b == q.y.size()) S.nonzeroHi = std::numeric_limits<float>::infinity();
        S.cubicTables.nzLo = S.nonzeroLo;
        S.cubicTables.nzHi = S.nonzeroHi;
    }
    if (S.cubicWalk.cells && !isMax && S.nonzeroLo > -std::numeric_limits<float>::infinity()) {
        // A cell whose byte is below the bound's of nzLo has every corner at least a byte's step
        // below it. (Not for the scalar march: it reads the corners anyway.)
        const CellMaxBytes& cmb = fields.cellMaxBytes(t.operand);
        S.cubicTables.cellMax = cmb.q.data();
        S.cubicTables.cellMaxNeeded = std::max(0, cmb.below(S.nonzeroLo));
    }
    const int W = camera.width, H = camera.height;
    RenderResult out = blankResult(W, H, t, S.h);
    std::vector<double> sumAcc(isSum ? size_t(W) * H : 0, 0.0);
    S.out = &out;
    S.sumAcc = &sumAcc;

    const bool rich = S.chroma || S.shading || S.context;
    const cpu::TileCaster cast = cpu::pickTileCaster(t.kind, preint, s.split_at_cells, rich);

    constexpr int tile = cpu::kTile;
    const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile, tiles = tilesX * tilesY;
    // The set-up above (fields, macro cells, skip tables) takes a good part of a second on a large
    // volume: a cancel asked meanwhile is heard here, not after the first tile.
    if (s.progress && !s.progress("render", 0, tiles, "tiles")) throw Cancelled();
    std::atomic<int> nextTile{0};
    int tilesDone = 0;  // under progressMutex
    std::atomic<bool> cancelled{false};
    std::atomic<std::uint64_t> samplesTotal{0}, skippedTotal{0};
    std::mutex progressMutex;
    // A tile of a dense volume at a fine step takes a good part of a second on a loaded machine: each
    // worker asks the progress callback (at most every 20 ms) between the rows of its tile too, so a
    // cancel is heard within a row rather than after the tile.
    const std::function<bool()> keepGoing = [&]() -> bool {
        if (cancelled.load(std::memory_order_relaxed)) return false;
        thread_local std::chrono::steady_clock::time_point lastAsked{};
        const auto now = std::chrono::steady_clock::now();
        if (now - lastAsked < std::chrono::milliseconds(20)) return true;
        lastAsked = now;
        std::lock_guard lock(progressMutex);
        if (!s.progress("render", tilesDone, tiles, "tiles")) cancelled = true;
        return !cancelled;
    };
    if (s.progress) S.keepGoing = &keepGoing;
    parallelFor(0, workerCount(), [&](std::ptrdiff_t w0, std::ptrdiff_t w1) {
        for (std::ptrdiff_t w = w0; w < w1; ++w) {
            cpu::Counters n;
            for (int i = nextTile++; i < tiles && !cancelled; i = nextTile++) {
                const int tx = (i % tilesX) * tile, ty = (i / tilesX) * tile;
                cast(S, tx, ty, std::min(W, tx + tile), std::min(H, ty + tile), n);
                if (s.progress) {  // from whichever thread finished the tile, one call at a time, counts in order
                    std::lock_guard lock(progressMutex);
                    if (!s.progress("render", ++tilesDone, tiles, "tiles")) cancelled = true;
                }
            }
            samplesTotal += n.samples;
            skippedTotal += n.skipped;
        }
    });
    if (cancelled) throw Cancelled();

    if (isSum) sumToLuminance(sumAcc, t, out);
    out.samples = samplesTotal;
    out.skipped_samples = skippedTotal;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.cpu_seconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    return out;
}

void provideCpuRenderers(RendererRegistry& registry) {
    registry.provide(kCpuRaycasterName, [] { return std::make_unique<CpuRaycaster>(); });
}

}  // namespace hdrvr
