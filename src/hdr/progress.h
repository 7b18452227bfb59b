#pragma once
// One progress type for all long work (scan, load, gradients, render, factorization). The callback
// gets a fraction in [0, 1] and a short stage name; returning false cancels (the work then throws
// hdrvr::Cancelled). An empty function means "nobody is listening".
#include <functional>
#include <string_view>

namespace hdrvr {

using ProgressCallback = std::function<bool(double fraction, std::string_view stage)>;

}  // namespace hdrvr
