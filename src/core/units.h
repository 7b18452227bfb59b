#pragma once
// Units as types (STYLE.md §2): a luminance is never a bare double.
#include <compare>

namespace hdrvr {

// Absolute luminance in cd/m². Never "1.0 = 100 nits".
struct Luminance {
    double cd_m2 = 0.0;
    friend auto operator<=>(const Luminance&, const Luminance&) = default;
};

// Index of the DICOM PS3.14 Grayscale Standard Display Function: one unit is one just-noticeable
// difference. The standard defines it on 1..1023; hdrvr extends it (see gsdf.h).
struct JndIndex {
    double value = 0.0;
    friend auto operator<=>(const JndIndex&, const JndIndex&) = default;
};

}  // namespace hdrvr
