#pragma once
// The crop box in the 3D views, as 3D Slicer's ROI widget shows it: the box's twelve edges projected
// with the view's camera (render/camera.h CameraRig::project; edges between two faces turned away
// from the viewer dashed and dimmer) and a handle at each face centre, coloured by its axis like the
// orientation marker (L/R red, A/P green, S/I blue). Dragging a handle moves that face along its axis:
// the mouse motion projected onto the face normal's direction on the screen, in mm, kept within the
// volume's bounds and short of the opposite face. Handles whose normal points nearly along the
// viewing direction are hidden (a drag along them would be ill-conditioned, and they would sit on the
// box's middle where a press means "rotate").
//
// One CropBoxHandles serves both 3D views (RenderView and the hosted VTK view): each view forwards its
// mouse events to it first (a press on a handle drags the face, anywhere else the view rotates as
// before) and shows it through a CropBoxOverlay child, so both draw the same from the same camera.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "render/cuts.h"
#include <array>
#include <functional>
#include <memory>
#endif

#include <QObject>
#include <QPointF>
#include <QRectF>
#include <QWidget>

class QPainter;

namespace hdrvr::viewer {

// How a 3D view shows its camera's image: the camera (its width and height: the image's raster in
// pixels) and the widget rectangle that raster fills.
struct ViewFrame {
    Camera camera;
    QRectF imageRect;
};

class CropBoxHandles : public QObject {
    Q_OBJECT
public:
    static constexpr double kHandleRadiusPx = 6;  // drawn radius; a press within 2 px more grabs it
    // The volume whose bounds the faces stay in (and whose centre the camera orbits); null: nothing shown.
    void setVolume(std::shared_ptr<const Volume> v);
    // The box shown (LPS mm), e.g. the Cuts dock's values; ignored while a handle is dragged.
    void setBox(const CropBox& box);
    const CropBox& box() const { return box_; }
    // Whether the box and its handles are drawn and take the mouse.
    void setVisible(bool on);
    bool visible() const { return visible_ && volume_; }

    // Face f = 2·axis + side (side 0: the low face, 1: the high face; the Cuts dock's spin-box order).
    // Its handle's widget position; nullopt when hidden (not visible, or its normal is along the view).
    std::optional<QPointF> handlePosition(int face, const ViewFrame& frame) const;
    // The face whose handle is under `pos` (front-facing handles first), −1 for none.
    int handleAt(QPointF pos, const ViewFrame& frame) const;
    int hovered() const { return hovered_; }
    int dragged() const { return dragged_; }

    void paint(QPainter& p, const ViewFrame& frame) const;

    // The views' mouse: each returns whether it took the event (a press on a handle, a move or release
    // of a handle drag). move() also tracks the hover (the highlight and the host's cursor).
    bool press(QPointF pos, const ViewFrame& frame);
    bool move(QPointF pos, const ViewFrame& frame, QWidget* host);
    bool release(QWidget* host);
    void leave(QWidget* host);  // the mouse left the host: no hover

signals:
    // A handle moved the box (dragging = true), or a drag that moved it ended (false, the final box).
    void boxDragged(hdrvr::CropBox box, bool dragging);
    void changed();  // repaint the overlays

private:
    // Widget pixels the face's handle moves per mm of the face along its outward axis (its normal's
    // screen direction times the scale), at the face centre.
    QPointF screenPerMm(int face, const ViewFrame& frame) const;
    bool faceTowardsViewer(int face, const ViewFrame& frame) const;
    void setHover(int face, QWidget* host, const ViewFrame& frame);
    std::shared_ptr<const Volume> volume_;
    CropBox box_, bounds_;
    bool visible_ = false;
    int hovered_ = -1, dragged_ = -1;
    CropBox dragStart_;
    QPointF pressPos_, dragAxis_;
};

// A transparent child of a 3D view that covers it, lets the mouse through, and paints the handles
// with the host's frame (read when it paints).
class CropBoxOverlay : public QWidget {
public:
    CropBoxOverlay(QWidget* host, CropBoxHandles* handles, std::function<ViewFrame()> frame);

protected:
    void paintEvent(QPaintEvent*) override;
    bool eventFilter(QObject* watched, QEvent* e) override;

private:
    CropBoxHandles* handles_;
    std::function<ViewFrame()> frame_;
};

}  // namespace hdrvr::viewer
