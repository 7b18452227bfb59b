#pragma once
// `hdrvr-viewer --bench-tf-edit`: the time from a TF edit (a control point dragged in the editor with
// real mouse events) to the updated image in the 3D view, at preview quality (while dragging) and at
// full quality (after the release), per operator. Prints one JSON object.
class QString;

namespace hdrvr::viewer {
class MainWindow;
int runTfEditBenchmark(MainWindow& window, int repeats, const QString& operators);
// `hdrvr-viewer --bench-hosted-view`: the VTK GPU path hosted in the 3D view's QOpenGLWidget; per
// operator, the time from a rotate drag's mouse move to the painted level-of-detail frame and from
// the release to the painted full-quality frame (the widget's own paint, its ray cast in ms beside),
// at the hosted view's size. Selects the vtk-gpu renderer. Prints one JSON object.
int runHostedViewBenchmark(MainWindow& window, int repeats, const QString& operators);
// `hdrvr-viewer --bench-interactions`: for each change a reader makes to the 3D view — wheel zoom,
// rotate drag, operator change, display change, image-size change — the time from the event to the
// first image shown (the preview) and to the full-quality frame, with the renderer the window uses.
// Prints one JSON object.
int runInteractionBenchmark(MainWindow& window, int repeats);
}  // namespace hdrvr::viewer
