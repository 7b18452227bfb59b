#pragma once
// The 3D views' orientation marker: three labelled axes (L/R red, A/P green, S/I blue) in a corner
// that turn with the camera (render/mpr.h orientationMarker, the renderer's own camera frame), drawn
// by the viewer over the 3D image, so the CPU view and the hosted VTK view show the same.
#ifndef Q_MOC_RUN
#include "render/camera.h"
#endif

#include <QRectF>
#include <QWidget>

#include <functional>

class QPainter;

namespace hdrvr::viewer {

// Draws the marker centred in `box` (a square a few tens of pixels wide), the axes pointing away from
// the viewer drawn first and dimmer.
void paintOrientationMarker(QPainter& p, const QRectF& box, const Camera& camera);
// The marker's box in a view of this size: the bottom-left corner, 72 px (less in small views).
QRectF orientationMarkerBox(const QSize& view);

// The marker as a transparent child of a 3D view (a QWidget or the hosted QOpenGLWidget): it keeps to
// the host's bottom-left corner, lets the mouse through, and reads the camera when it paints; the host
// calls update() when its camera changes.
class OrientationMarkerOverlay : public QWidget {
public:
    OrientationMarkerOverlay(QWidget* host, std::function<Camera()> camera);

protected:
    void paintEvent(QPaintEvent*) override;
    bool eventFilter(QObject* watched, QEvent* e) override;

private:
    std::function<Camera()> camera_;
};

}  // namespace hdrvr::viewer
