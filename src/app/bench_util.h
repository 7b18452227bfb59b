#pragma once
// Small figures every `hdrvr bench …` benchmark reports the same way.
#include <sys/resource.h>

#include <algorithm>
#include <string>
#include <vector>

namespace hdrvr::cli {

// The median of the timed runs (the upper one of the two middle values for an even count).
inline double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// CPU seconds (user + system) used so far by this process (RUSAGE_SELF) or by its waited-for
// children (RUSAGE_CHILDREN): a figure that, unlike wall time, does not grow when other jobs share the cores.
inline double cpuSeconds(int who) {
    rusage u{};
    getrusage(who, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// `s` as one word for /bin/sh.
inline std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

}  // namespace hdrvr::cli
