#pragma once
// One progress type for all long work (scan, load, gradients, render, factorization, writing). The
// work reports a ProgressReport: the stage, the fraction of it done in [0, 1] and, where the work
// counts things, done of total in a unit. Returning false cancels (the work then throws
// hdrvr::Cancelled). An empty callback means "nobody is listening".
//
// A listener takes either the whole report (the command line shows "decode 120/512 slices") or just
// (double fraction, std::string_view stage) (a progress bar); both are the same callback, so the
// CLI and the GUI see the same reports.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>
#include <type_traits>
#include <utility>

namespace hdrvr {

struct ProgressReport {
    std::string_view stage;  // "scan", "decode", "render", … (short, lower case)
    double fraction = 0;     // of this stage, in [0, 1]
    std::int64_t done = 0;   // units done of `total`; total 0: the work does not count units
    std::int64_t total = 0;
    std::string_view unit;   // what done and total count, plural: "files", "slices", "tiles", "frames"

    // A fraction of `stage` that counts no units.
    static ProgressReport fractionOf(std::string_view stage, double fraction) { return {stage, fraction, 0, 0, {}}; }
    // `done` of `total` `unit`; the fraction follows (0 when total is 0).
    static ProgressReport counted(std::string_view stage, std::int64_t done, std::int64_t total, std::string_view unit) {
        return {stage, total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0, done, total, unit};
    }
};

class ProgressCallback {
public:
    ProgressCallback() = default;
    ProgressCallback(std::nullptr_t) {}  // "nobody is listening"

    // Any callable taking the report, or (double fraction, std::string_view stage), returning bool.
    template <typename F>
        requires(!std::is_same_v<std::remove_cvref_t<F>, ProgressCallback> &&
                 (std::is_invocable_r_v<bool, std::decay_t<F>&, const ProgressReport&> ||
                  std::is_invocable_r_v<bool, std::decay_t<F>&, double, std::string_view>))
    ProgressCallback(F&& f) {  // NOLINT(bugprone-forwarding-reference-overload): constrained, never a copy
        using D = std::decay_t<F>;
        if constexpr (std::is_constructible_v<bool, const D&>)  // an empty std::function or a null pointer
            if (!static_cast<bool>(f)) return;
        if constexpr (std::is_invocable_r_v<bool, D&, const ProgressReport&>)
            fn_ = std::forward<F>(f);
        else
            fn_ = [g = D(std::forward<F>(f))](const ProgressReport& r) mutable -> bool { return g(r.fraction, r.stage); };
    }

    explicit operator bool() const noexcept { return static_cast<bool>(fn_); }
    bool operator()(const ProgressReport& r) const { return fn_(r); }
    bool operator()(double fraction, std::string_view stage) const { return fn_(ProgressReport::fractionOf(stage, fraction)); }
    bool operator()(std::string_view stage, std::int64_t done, std::int64_t total, std::string_view unit) const {
        return fn_(ProgressReport::counted(stage, done, total, unit));
    }

private:
    std::function<bool(const ProgressReport&)> fn_;
};

// The progress of one part of larger work, e.g. one render of a benchmark's many: a report of the
// part at fraction f reaches `outer` as `whole` (its stage, done, total and unit) at fraction
// lo + f (hi − lo), so the outer line keeps moving, and cancelling the whole cancels the part.
// `whole`'s stage and unit must outlive the returned callback (string literals do).
inline ProgressCallback progressPart(const ProgressCallback& outer, const ProgressReport& whole, double lo, double hi) {
    if (!outer) return {};
    return [outer, whole, lo, hi](const ProgressReport& part) {
        ProgressReport r = whole;
        r.fraction = lo + part.fraction * (hi - lo);
        return outer(r);
    };
}

}  // namespace hdrvr
