#pragma once
// The 3D view: paints the tone-mapped image of the latest render and turns the mouse into camera
// changes with the usual conventions: left drag rotates (azimuth/elevation), middle drag or
// Shift+left drag pans, right drag or the wheel zooms, double-click or R resets. The camera orbits the
// volume centre (render/camera.h), so panning moves the rendered image within the view.
// While the mouse is dragging the view asks for previews (level of detail); it asks for full quality
// once the mouse has been still for `settleMs` or the button is released.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "render/camera.h"
#endif

#include <QImage>
#include <QPointF>
#include <QTimer>
#include <QWidget>

class QMouseEvent;

namespace hdrvr::viewer {

class CropBoxHandles;
struct ViewFrame;

// The 3D views' mouse conventions (RenderView and the hosted VTK view): what a press starts, and
// the tooltip that says so.
enum class ViewDrag { None, Rotate, Pan, Zoom };
ViewDrag viewDragFor(const QMouseEvent& press);
QString viewMouseHelp();

class RenderView : public QWidget {
    Q_OBJECT
public:
    explicit RenderView(QWidget* parent = nullptr);

    void setImage(const QImage& image, const QString& caption);
    const QImage& image() const { return image_; }
    const Camera& camera() const { return camera_; }
    void setCamera(const Camera& c);
    void resetCamera();
    QPointF pan() const { return pan_; }
    bool interacting() const { return dragging_; }
    void setProgress(double fraction);  // < 0 hides the progress bar
    // The crop box's handles (crop_box_handles.h): drawn over the image; a press on one drags its face.
    void setCropHandles(CropBoxHandles* handles);
    // The camera at the shown image's raster and the widget rectangle the image fills.
    ViewFrame viewFrame() const;
    static constexpr int settleMs = 180;

signals:
    // The camera changed; preview = true while the mouse is dragging.
    void cameraChanged(bool preview);
    void resized();  // the widget's size changed (the render size may follow it)

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;
    void mouseReleaseEvent(QMouseEvent*) override;
    void mouseDoubleClickEvent(QMouseEvent*) override;
    void wheelEvent(QWheelEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void resizeEvent(QResizeEvent*) override;
    void leaveEvent(QEvent*) override;

private:
    using Drag = ViewDrag;
    QRectF imageRect() const;
    QImage image_;
    QString caption_;
    Camera camera_;
    QPointF pan_{0, 0};  // in view pixels
    Drag drag_ = Drag::None;
    bool dragging_ = false;
    QPointF last_;
    double progress_ = -1;
    QTimer settle_;
    QWidget* marker_ = nullptr;  // the orientation marker (orientation_marker.h)
    CropBoxHandles* handles_ = nullptr;
};

}  // namespace hdrvr::viewer
