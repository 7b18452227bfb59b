#pragma once
// A saved scene (.hdrvr.json): everything that decides the image the viewer renders, so that
// `hdrvr render --scene FILE` renders the same one and the viewer can open it again. Part of
// hdrvr_render_io (nlohmann-json). Versioned:
//   {"format": "hdrvr-scene", "version": 1,
//    "study":   {"path": P, "series": SEL, "series_uid": U, "study_uid": U},   ("" path: the built-in phantom)
//    "operator": "dvr",
//    "tf":      {"preset": NAME, "operand": "value", "unit": "jnd", "level": [[x, y], …], "a_star": …, "b_star": …},
//    "focus_context": {"budget_jnd": B},                                         (absent: off)
//    "bind":    {"reference_mm": 0, "sum_normalization": "reference-length"|"image-max", "table_size": 4096,
//                "peak_margin_jnd": 0.001},
//    "camera":  {"projection": "orthographic"|"perspective", "azimuth_deg", "elevation_deg", "zoom", "fov_deg",
//                "width", "height"},                                              (render/camera.h)
//    "render":  {"renderer": "cpu-raycaster", "step_voxels", "preintegrate", "early_termination",
//                "empty_space_skipping", "split_at_cells", "cubic_cells" (optional, false),
//                "cubic_max_step_voxels" (optional, 0),
//                "shading": {"enabled", "limit_jnd", "ambient", "diffuse", "specular", "shininess"}},
//    "cuts":    {"crop_mm": {"lo": [x, y, z], "hi": [x, y, z]}, "clips": [{"normal": [..], "offset": d}, …],
//                "slab": {"centre_mm": [..], "thickness_mm": t, "normal": [..]}},  (render/cuts.h; each optional)
//    "display": {"profile": NAME|FILE, "jnd_steps": N, "factorization": "jnd-optimal", "tone_map": "log-linear",
//                "exposure_stops": 0, "preview_screen": NAME}}
// The TF's levels are in JND of the display the scene was saved on (display.jnd_steps of them); on
// another display they keep their fraction of its JND budget (levelsFor), as presets and the viewer's
// display change do. The camera is the orbit camera of render/camera.h: its angles, zoom and field of
// view fix the eye, the focal point (the volume's centre) and the up vector for a given volume.
// The study is referred to by the path it was opened from and its DICOM UIDs; no patient name, ID or
// birth date is stored. Numbers are written with round-trip precision (a scene read back renders the
// same rays).
#include "render/auto_tf.h"
#include "render/camera.h"
#include "render/cuts.h"
#include "render/operators.h"
#include "render/transfer_function.h"
#include "render/volume_renderer.h"

#include <filesystem>
#include <optional>
#include <string>

namespace hdrvr {

constexpr const char* kSceneFormat = "hdrvr-scene";
constexpr int kSceneVersion = 1;

struct SceneStudy {
    std::string path;      // as opened (DICOM folder/DICOMDIR/file, NRRD, Stanford folder, raw spec); "" = built-in phantom
    std::string series;    // the DICOM series selector ("UID" or "UID#stack"); "" = the default candidate
    std::string seriesUid, studyUid;  // DICOM Series / Study Instance UID; "" when not DICOM
    bool operator==(const SceneStudy&) const = default;
};

struct Scene {
    SceneStudy study;
    Operator op = Operator::Dvr;
    TransferFunction tf;   // the user's TF (before focus+context), levels in JND of the display (jnd_steps)
    std::string preset;    // the preset the TF came from, "" when none
    std::optional<double> context_budget_jnd;  // focus+context on, with this budget (JND of the display)
    std::optional<ValueRange> focus_range;     // its focus by value (auto_tf.h), else where the TF is non-zero
    BindOptions bind;
    Camera camera;         // width × height: the render size
    std::string renderer = "cpu-raycaster";
    RenderSettings settings;  // step, quality switches, shading, cuts (progress is not stored)
    std::string profile = "hdr-projector-2700";  // display profile: a name, or the path of a profile file
    int jnd_steps = 1;     // the display's JND budget the TF levels (and budget) are in
    std::string factorization = "jnd-optimal";
    std::string tone_map = "log-linear";  // the viewer's preview: "log-linear" or "jnd-range"
    double exposure_stops = 0;            // log-linear tone map, −8 … +8
    std::string preview_screen;           // the preview screen's profile, "" when not recorded

    // The TF and the focus+context budget on a display with `jndSteps` JNDs: levels scaled by
    // jndSteps / jnd_steps (the budget kept below jndSteps), identical when the display is the scene's.
    TransferFunction levelsFor(int jndSteps) const;
    std::optional<double> budgetFor(int jndSteps) const;
};

// JSON text of a scene; parseScene(sceneToJson(s)) gives s back (render progress callbacks aside).
std::string sceneToJson(const Scene& scene);
// Throws InputError naming `origin`, the key (as "camera.zoom"), the value and what was expected;
// unknown keys are refused, listing the valid ones; a format or version this build does not read is refused.
Scene parseScene(const std::string& jsonText, const std::string& origin);
Scene loadScene(const std::filesystem::path& file);
// Writes the scene atomically (a temporary file renamed over `file`); OutputError when it cannot.
void saveScene(const Scene& scene, const std::filesystem::path& file);

}  // namespace hdrvr
