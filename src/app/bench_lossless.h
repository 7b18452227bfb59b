#pragma once
// The `lossless` search of `hdrvr bench render`: per operator, our fastest setting whose images no
// observer can tell from the converged reference (p99 ≤ 1 JND and max ≤ 5 JND on every view, no
// non-finite pixel), its median time over a grid of views, and VTK's fixed-point CPU mapper at its
// own settings (step 1, linear interpolation, the same TF) over the same views in the same run.
#include "core/progress.h"
#include "hdr/display/display_profile.h"
#include "render/camera.h"
#include "render/derived_fields.h"
#include "render/operators.h"
#include "render/transfer_function.h"
#include "render/volume_renderer.h"

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace hdrvr::cli {

// The bound a pick must meet, in JND of the bench's display profile: the worst view's p99 and the
// worst pixel of all views.
inline constexpr double kLosslessP99Jnd = 1.0;
inline constexpr double kLosslessMaxJnd = 5.0;

// One kind of setting (the same pre-integration and splitting) at steps from coarse to fine. The
// search tries them in that order and stops at the first that meets the bound: the finer ones are
// slower (a render's time grows with 1/step), so none of them could be the pick.
struct LosslessFamily {
    std::string name;                      // "pre-int., split"
    std::vector<RenderSettings> settings;  // coarse to fine
};

// Every candidate the search may pick, per operator kind: settings the viewer and `hdrvr render` use
// (step, pre-integration, splitting at cell planes; early termination at its default). New ideas are
// added here.
std::vector<LosslessFamily> losslessCandidates(OperatorKind kind);

// A setting as the bench prints it: "pre-int., split, step 0.5".
std::string losslessLabel(const LosslessFamily& family, const RenderSettings& s);

// The views the search times: `azimuths` evenly spaced from 0° (0, 45, …, 315 for 8), at elevations
// 10°, 40° and 70° (the first `elevations` of them).
struct ViewGrid {
    int azimuths = 8, elevations = 2;
};
inline constexpr int kMaxViewElevations = 3;
// "AZxEL" (e.g. "8x2"); UsageError naming `option` and the text when it does not parse, AZ is not in
// 1..360, or EL is not in 1..kMaxViewElevations.
ViewGrid parseViewGrid(const std::string& text, const std::string& option);
std::vector<Camera> gridViews(const ViewGrid& grid, int size);
// The indices into gridViews(grid, …) of `count` views spread over it: the k-th at azimuth index
// ⌊k·AZ/count⌋ and elevation index k mod EL (so 2 of 8x2 are 0°/10° and 180°/40°). UsageError naming
// `option` unless 1 ≤ count ≤ AZ·EL.
std::vector<std::size_t> spreadViews(const ViewGrid& grid, int count, const std::string& option);

struct LosslessOperator {
    Operator op;
    TransferFunction tf;
    std::string tf_label;  // how the TF was chosen, for the output
};

struct LosslessOptions {
    std::vector<Camera> views;             // timed
    std::vector<std::size_t> error_views;  // indices into views: where the error is measured
    bool vtk = false;                      // run VTK's fixed-point mapper (needs an X display)
    std::string no_vtk_reason;             // why not, when !vtk
};

// The `lossless` object, keyed by operator name (see the README's bench render section). Throws
// Cancelled when `progress` returns false.
nlohmann::json benchLossless(const DerivedFields& fields, const DisplayProfile& profile,
                             const std::vector<LosslessOperator>& ops, const LosslessOptions& options,
                             const ProgressCallback& progress);

// The human-readable lines: one per operator, then each operator's candidate table.
void printLossless(const nlohmann::json& lossless, std::ostream& out);

}  // namespace hdrvr::cli
