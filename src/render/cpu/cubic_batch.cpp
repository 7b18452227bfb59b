#include "render/cpu/cubic_batch.h"

#include "core/error.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>

namespace hdrvr::cpu {

namespace {

bool cpuHas(SimdLevel level) {
    switch (level) {
        case SimdLevel::Scalar: return true;
#if HDRVR_X86_SIMD
        case SimdLevel::Avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
        case SimdLevel::Avx512: return __builtin_cpu_supports("avx512f");
#else
        case SimdLevel::Avx2:
        case SimdLevel::Avx512: return false;  // (not an x86-64 build: the variants are not built)
#endif
    }
    return false;
}

SimdLevel levelAtStartUp() {
    SimdLevel best = SimdLevel::Scalar;
    for (SimdLevel l : {SimdLevel::Avx2, SimdLevel::Avx512})
        if (cpuHas(l)) best = l;
    // A site can hold renders to a lower level (a CPU whose wide units throttle the clock, or to
    // compare); a level the CPU lacks, or a name not known, is ignored.
    if (const char* want = std::getenv("HDRVR_SIMD")) {
        for (SimdLevel l : {SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512})
            if (std::strcmp(want, simdLevelName(l)) == 0 && int(l) <= int(best)) return l;
    }
    return best;
}

std::atomic<int>& active() {
    static std::atomic<int> level{int(levelAtStartUp())};
    return level;
}

}  // namespace

bool simdLevelSupported(SimdLevel level) { return cpuHas(level); }

SimdLevel activeSimdLevel() { return SimdLevel(active().load(std::memory_order_relaxed)); }

void forceSimdLevel(SimdLevel level) {
    if (!cpuHas(level)) throw Error(std::string("cpu-raycaster: this CPU cannot run the ") + simdLevelName(level) + " kernels");
    active().store(int(level), std::memory_order_relaxed);
}

const char* simdLevelName(SimdLevel level) {
    switch (level) {
        case SimdLevel::Scalar: return "scalar";
        case SimdLevel::Avx2: return "avx2";
        case SimdLevel::Avx512: return "avx512";
    }
    return "unknown";
}

CubicBatchKernel cubicBatchKernel(SimdLevel level) {
#if HDRVR_X86_SIMD
    switch (level) {
        case SimdLevel::Scalar: return nullptr;
        case SimdLevel::Avx2: return &cubicBatchAvx2;
        case SimdLevel::Avx512: return &cubicBatchAvx512;
    }
#endif
    (void)level;
    return nullptr;
}

CubicWalkKernel cubicWalkKernel(SimdLevel level) {
#if HDRVR_X86_SIMD
    switch (level) {
        case SimdLevel::Scalar: return {nullptr, nullptr};
        case SimdLevel::Avx2: return {&cubicCellsAvx2, &cubicFinishAvx2};
        case SimdLevel::Avx512: return {&cubicCellsAvx512, &cubicFinishAvx512};
    }
#endif
    (void)level;
    return {nullptr, nullptr};
}

}  // namespace hdrvr::cpu
