#pragma once
// A number as error messages show it: shortest round-trippable-enough text ("0.5", "1e-06", "nan").
#include <sstream>
#include <string>

namespace hdrvr {

inline std::string formatNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace hdrvr
