#pragma once
// gtest assertions on a JND comparison (compareInJnd, hdr/jnd_error.h), for every test that compares
// images. A failure says which figure missed, by how much as a multiple of the tolerance, and where
// the worst pixel is with the two luminances there; a NaN/Inf pixel or an empty comparison fails
// whatever the figures over the finite pixels say. Use as
//     EXPECT_PRED_FORMAT2(hdrvr::test::jndP99Below, compareInJnd(got, expected), 0.5) << "context";
// (Below: strictly under the tolerance, as EXPECT_LT; AtMost: as EXPECT_LE.)
#include "hdr/perception/jnd_error.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>

namespace hdrvr::test {

namespace detail {

inline ::testing::AssertionResult jndWithin(const char* statsExpr, const char* tolExpr, const JndErrorStats& e, double tol,
                                            const char* figure, double value, bool strict) {
    const bool inside = strict ? value < tol : value <= tol;
    if (inside && e.nonfinite == 0 && e.compared > 0) return ::testing::AssertionSuccess();
    std::ostringstream o;
    // The tolerance's expression, where it is more than the number itself.
    char* end = nullptr;
    std::strtod(tolExpr, &end);
    const std::string named = *end == '\0' ? "" : std::string(tolExpr) + " = ";
    o << statsExpr << ": ";
    if (e.compared == 0) {
        o << "no pixel compared";
    } else if (!inside) {
        o << figure << " " << value << " JND is " << value / tol << "x the tolerance " << named << tol << " JND (must be "
          << (strict ? "below it" : "at most it") << ")";
    } else {
        o << figure << " " << value << " JND is within the tolerance " << named << tol << " JND";
    }
    if (e.compared > 0)
        o << "; worst pixel (" << e.worst_x << ", " << e.worst_y << "): expected " << e.worst_expected_cd_m2 << " cd/m², got "
          << e.worst_got_cd_m2 << " cd/m² (" << e.max << " JND, " << e.max / tol << "x the tolerance); mean " << e.mean
          << " JND, p99 " << e.p99 << " JND over " << e.compared << " pixels";
    o << "; NaN/Inf pixels: " << e.nonfinite << (e.nonfinite ? " (must be none)" : "");
    return ::testing::AssertionFailure() << o.str();
}

}  // namespace detail

inline ::testing::AssertionResult jndP99Below(const char* s, const char* t, const JndErrorStats& e, double tol) {
    return detail::jndWithin(s, t, e, tol, "p99", e.p99, true);
}
inline ::testing::AssertionResult jndP99AtMost(const char* s, const char* t, const JndErrorStats& e, double tol) {
    return detail::jndWithin(s, t, e, tol, "p99", e.p99, false);
}
inline ::testing::AssertionResult jndMaxBelow(const char* s, const char* t, const JndErrorStats& e, double tol) {
    return detail::jndWithin(s, t, e, tol, "max", e.max, true);
}
inline ::testing::AssertionResult jndMaxAtMost(const char* s, const char* t, const JndErrorStats& e, double tol) {
    return detail::jndWithin(s, t, e, tol, "max", e.max, false);
}
inline ::testing::AssertionResult jndMeanBelow(const char* s, const char* t, const JndErrorStats& e, double tol) {
    return detail::jndWithin(s, t, e, tol, "mean", e.mean, true);
}

}  // namespace hdrvr::test
