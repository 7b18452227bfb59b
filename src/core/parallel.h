#pragma once
// parallelFor over [begin, end) in contiguous chunks on std::thread (no pool: the work items here are
// whole images or volumes, so a thread start, ~20 µs, is noise). Body must not throw.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace hdrvr {

// 0: as many workers as hardware threads; else this many (ScopedWorkerCount).
inline std::atomic<unsigned>& workerCountOverride() {
    static std::atomic<unsigned> n{0};
    return n;
}

inline unsigned workerCount() {
    if (const unsigned o = workerCountOverride().load()) return o;
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1u : n;
}

// Pins parallelFor's worker count while it lives (benchmarks measure on a stated count; tests check
// that results do not depend on it). Process-wide: one at a time.
class ScopedWorkerCount {
public:
    explicit ScopedWorkerCount(unsigned n) : previous_(workerCountOverride().exchange(n)) {}
    ~ScopedWorkerCount() { workerCountOverride().store(previous_); }
    ScopedWorkerCount(const ScopedWorkerCount&) = delete;
    ScopedWorkerCount& operator=(const ScopedWorkerCount&) = delete;

private:
    unsigned previous_;
};

template <typename Body>
void parallelFor(std::ptrdiff_t begin, std::ptrdiff_t end, Body&& body, std::ptrdiff_t minChunk = 1) {
    const std::ptrdiff_t n = end - begin;
    if (n <= 0) return;
    const std::ptrdiff_t workers =
        std::min<std::ptrdiff_t>(workerCount(), std::max<std::ptrdiff_t>(1, n / std::max<std::ptrdiff_t>(1, minChunk)));
    if (workers <= 1) {
        body(begin, end);
        return;
    }
    std::vector<std::thread> threads;
    threads.reserve(workers - 1);
    const std::ptrdiff_t chunk = (n + workers - 1) / workers;
    for (std::ptrdiff_t w = 1; w < workers; ++w) {
        const std::ptrdiff_t b = begin + w * chunk, e = std::min(end, b + chunk);
        if (b < e) threads.emplace_back([&body, b, e] { body(b, e); });
    }
    body(begin, std::min(end, begin + chunk));
    for (auto& t : threads) t.join();
}

}  // namespace hdrvr
