#pragma once
// The 3D view of the VTK GPU path, hosted in a Qt6 QOpenGLWidget: VTK ray casts in the widget's own
// OpenGL context (render/vtk/embedded_view.h; Debian's VTK Qt module is Qt5-only, toolchain.md §5)
// and the widget shows the display-referred image of the float luminance: previewImage of
// display_image.h (the screen profile, the tone map and the exposure in f-stops), exactly what
// RenderView shows for the same result.
// The mouse conventions are RenderView's (render/camera.h orbitByDrag etc.): left drag rotates,
// middle or Shift+left drag pans, right drag or the wheel zooms, double-click or R resets. While the
// mouse drags (or the wheel turns) frames are rendered at level of detail (a quarter of the size
// per axis, a 4× coarser step); full quality once the mouse is released or has been still for
// `settleMs`.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "app/viewer/display_image.h"
#include "render/vtk/embedded_view.h"
#include <memory>
#endif

#include "app/viewer/crop_box_handles.h"
#include "app/viewer/render_view.h"

#include <QOpenGLWidget>
#include <QPointF>
#include <QTimer>

class QLabel;

namespace hdrvr::viewer {

// The default surface format the hosted view needs (OpenGL 3.2 core, RGBA8, depth, no multisampling):
// call before the QApplication is constructed (without it Mesa gives a compatibility context).
void setHostedViewSurfaceFormat();

class VtkGlView : public QOpenGLWidget {
    Q_OBJECT
public:
    explicit VtkGlView(QWidget* parent = nullptr);
    ~VtkGlView() override;

    // What to render (the bound tables of the latest render of the main window) and how to show it;
    // preview: at level of detail (a TF being dragged). Throws InputError as EmbeddedView::setScene
    // (e.g. a step out of range).
    void setScene(std::shared_ptr<const DerivedFields> fields, const RenderTables& tables, const RenderSettings& s,
                  bool preview = false);
    void setDisplay(std::shared_ptr<const DisplayProfile> screen, ToneMap toneMap, double exposureStops);

    // Text drawn over the image's top left corner, as RenderView does (empty: none).
    void setCaption(const QString& caption);
    const Camera& camera() const { return view_->camera(); }

    // The main window's mode (EmbeddedView::setDeferFullQuality): the widget paints level-of-detail
    // frames only, so the GUI thread never waits seconds for a software-rasterised full frame, and
    // the full-quality frame is the render worker's result for the same scene and camera.
    void setDeferFullQuality(bool on) { view_->setDeferFullQuality(on); }
    // Shows that result when it is for the current camera (returns whether it was taken).
    bool showResult(const RenderResult& r, const Camera& camera);

    void setCamera(const Camera& c);
    void resetCamera();
    // The crop box's handles (crop_box_handles.h), as RenderView has them.
    void setCropHandles(CropBoxHandles* handles);
    // The camera at the widget's device-pixel raster and the widget rectangle the image fills (panned).
    ViewFrame viewFrame() const;
    QPointF pan() const { return {view_->panOffset()[0], view_->panOffset()[1]}; }
    bool interacting() const { return view_->interacting(); }
    static constexpr int lodFactor = 4;
    static constexpr int settleMs = 180;

    // The last painted frame: its float result, whether it was a level-of-detail frame, its time.
    const EmbeddedView& embedded() const { return *view_; }
    // Why the last frame shows nothing: no OpenGL 3.2 context, or the render failed; empty when fine.
    QString lastError() const { return initError_.isEmpty() ? QString::fromStdString(view_->lastError()) : initError_; }

signals:
    // The camera changed; preview = true while the mouse drags (emitted after the widget scheduled
    // its own repaint); preview = false once the widget has painted its full-quality frame of the
    // settled camera. The main window needs it only for the full-quality float result.
    void cameraChanged(bool preview);
    // A frame was painted (after paintGL).
    void framePainted(bool levelOfDetail);

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;
    void mouseReleaseEvent(QMouseEvent*) override;
    void mouseDoubleClickEvent(QMouseEvent*) override;
    void wheelEvent(QWheelEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void leaveEvent(QEvent*) override;

private:
    using Drag = ViewDrag;
    void interact();  // LOD on, repaint, restart the settle timer
    void settle();    // full quality
    std::unique_ptr<EmbeddedView> view_;
    std::shared_ptr<const DisplayProfile> screen_;
    ToneMap toneMap_ = ToneMap::LogLinear;
    double exposure_ = 0;
    Drag drag_ = Drag::None;
    QPointF last_;
    QTimer settle_;
    QString initError_;
    QLabel* caption_ = nullptr;
    QWidget* marker_ = nullptr;  // the orientation marker (orientation_marker.h)
    CropBoxHandles* handles_ = nullptr;
    QMetaObject::Connection contextGone_;
    int paintedW_ = 0, paintedH_ = 0;  // the size of the last paint (deferred full quality)
    bool settledPending_ = false;  // cameraChanged(false) after the next full-quality paint
};

}  // namespace hdrvr::viewer
