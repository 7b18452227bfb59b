#pragma once
// `hdrvr-viewer --bench-tf-edit`: the time from a TF edit (a control point dragged in the editor with
// real mouse events) to the updated image in the 3D view, at preview quality (while dragging) and at
// full quality (after the release), per operator. Prints one JSON object.
class QString;

namespace hdrvr::viewer {
class MainWindow;
int runTfEditBenchmark(MainWindow& window, int repeats, const QString& operators);
}  // namespace hdrvr::viewer
