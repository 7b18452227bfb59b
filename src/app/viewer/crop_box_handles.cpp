#include "app/viewer/crop_box_handles.h"

#include <QEvent>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

namespace {

QPointF toWidget(const CameraRig& rig, const ViewFrame& f, const Vec3& p) {
    const CameraRig::ImagePoint q = rig.project(p);
    return {f.imageRect.x() + q.x / f.camera.width * f.imageRect.width(),
            f.imageRect.y() + q.y / f.camera.height * f.imageRect.height()};
}

Vec3 faceCentre(const CropBox& b, int face) {
    const int d = face / 2;
    Vec3 c{};
    for (int e = 0; e < 3; ++e) c[e] = 0.5 * (b.lo[e] + b.hi[e]);
    c[d] = face % 2 ? b.hi[d] : b.lo[d];
    return c;
}

QColor axisColour(int axis) {  // the orientation marker's (orientation_marker.cpp)
    return axis == 0 ? QColor(235, 80, 70) : axis == 1 ? QColor(90, 210, 90) : QColor(90, 150, 255);
}

// The crop box's outline colour on the slice views (slice_view.cpp), so the box reads as one object.
const QColor kEdgeColour(230, 80, 230);

double length(QPointF v) { return std::hypot(v.x(), v.y()); }

}  // namespace

void CropBoxHandles::setVolume(std::shared_ptr<const Volume> v) {
    volume_ = std::move(v);
    hovered_ = dragged_ = -1;
    if (volume_) bounds_ = box_ = volumeBounds(*volume_);
    emit changed();
}

void CropBoxHandles::setBox(const CropBox& box) {
    if (dragged_ >= 0 || box == box_) return;
    box_ = box;
    emit changed();
}

void CropBoxHandles::setVisible(bool on) {
    if (on == visible_) return;
    visible_ = on;
    if (!on) hovered_ = dragged_ = -1;
    emit changed();
}

QPointF CropBoxHandles::screenPerMm(int face, const ViewFrame& f) const {
    const CameraRig rig(f.camera, *volume_);
    const int d = face / 2;
    const Vec3 c = faceCentre(box_, face);
    Vec3 c1 = c;
    c1[d] += face % 2 ? 1.0 : -1.0;  // one mm outwards
    return toWidget(rig, f, c1) - toWidget(rig, f, c);
}

bool CropBoxHandles::faceTowardsViewer(int face, const ViewFrame& f) const {
    const CameraRig rig(f.camera, *volume_);
    const int d = face / 2;
    const double n = face % 2 ? 1.0 : -1.0;  // the outward normal's component on axis d
    Vec3 look = rig.forward();
    if (f.camera.projection == Camera::Projection::Perspective) {
        const Vec3 c = faceCentre(box_, face), e = rig.eye();
        look = {c[0] - e[0], c[1] - e[1], c[2] - e[2]};
    }
    return n * look[d] < 0;
}

std::optional<QPointF> CropBoxHandles::handlePosition(int face, const ViewFrame& f) const {
    if (!visible() || face < 0 || face > 5 || f.camera.width < 1 || f.camera.height < 1 || f.imageRect.isEmpty())
        return std::nullopt;
    // Hidden when the normal's screen length is under a quarter of the longest axis's: the normal is
    // within about 75° of the viewing direction.
    double longest = 0;
    for (int a = 0; a < 3; ++a) longest = std::max(longest, length(screenPerMm(2 * a + 1, f)));
    if (!(length(screenPerMm(face, f)) >= 0.25 * longest) || longest <= 0) return std::nullopt;
    const CameraRig rig(f.camera, *volume_);
    if (f.camera.projection == Camera::Projection::Perspective && rig.project(faceCentre(box_, face)).depth <= 0)
        return std::nullopt;  // behind the eye
    return toWidget(rig, f, faceCentre(box_, face));
}

int CropBoxHandles::handleAt(QPointF pos, const ViewFrame& f) const {
    int best = -1;
    double bestScore = 0;
    for (int face = 0; face < 6; ++face) {
        const auto h = handlePosition(face, f);
        if (!h) continue;
        const double dist = length(*h - pos);
        if (dist > kHandleRadiusPx + 2) continue;
        // Front-facing handles win over those behind them; then the nearer one.
        const double score = dist - (faceTowardsViewer(face, f) ? 100.0 : 0.0);
        if (best < 0 || score < bestScore) {
            best = face;
            bestScore = score;
        }
    }
    return best;
}

void CropBoxHandles::paint(QPainter& p, const ViewFrame& f) const {
    if (!visible() || f.camera.width < 1 || f.camera.height < 1 || f.imageRect.isEmpty()) return;
    const CameraRig rig(f.camera, *volume_);
    bool front[6];
    for (int face = 0; face < 6; ++face) front[face] = faceTowardsViewer(face, f);
    auto corner = [&](int c) {
        return Vec3{c & 1 ? box_.hi[0] : box_.lo[0], c & 2 ? box_.hi[1] : box_.lo[1], c & 4 ? box_.hi[2] : box_.lo[2]};
    };
    p.save();
    p.setRenderHint(QPainter::Antialiasing, true);
    // Hidden edges first (a box is convex: an edge is hidden when both faces it joins face away).
    for (int pass = 0; pass < 2; ++pass) {
        for (int c = 0; c < 8; ++c)
            for (int d = 0; d < 3; ++d) {
                if (c & (1 << d)) continue;
                bool visibleEdge = false;
                for (int e = 0; e < 3; ++e)
                    if (e != d) visibleEdge |= front[2 * e + ((c >> e) & 1)];
                if (visibleEdge != (pass == 1)) continue;
                if (f.camera.projection == Camera::Projection::Perspective &&
                    (rig.project(corner(c)).depth <= 0 || rig.project(corner(c | (1 << d))).depth <= 0))
                    continue;
                QPen pen(visibleEdge ? kEdgeColour : kEdgeColour.darker(160), visibleEdge ? 1.6 : 1.0,
                         visibleEdge ? Qt::SolidLine : Qt::DashLine);
                p.setPen(pen);
                p.drawLine(toWidget(rig, f, corner(c)), toWidget(rig, f, corner(c | (1 << d))));
            }
    }
    // Handles: those facing away first and dimmer; the hovered or dragged one larger, with a white ring.
    for (int pass = 0; pass < 2; ++pass)
        for (int face = 0; face < 6; ++face) {
            if (front[face] != (pass == 1)) continue;
            const auto h = handlePosition(face, f);
            if (!h) continue;
            const bool hot = face == hovered_ || face == dragged_;
            QColor fill = axisColour(face / 2);
            if (!front[face]) fill = fill.darker(170);
            if (hot) fill = fill.lighter(135);
            const double r = kHandleRadiusPx * (hot ? 1.35 : 1.0);
            p.setPen(QPen(hot ? QColor(255, 255, 255) : QColor(20, 20, 20), hot ? 2.0 : 1.0));
            p.setBrush(fill);
            p.drawEllipse(*h, r, r);
        }
    p.restore();
}

bool CropBoxHandles::press(QPointF pos, const ViewFrame& f) {
    const int face = handleAt(pos, f);
    if (face < 0) return false;
    dragged_ = face;
    dragStart_ = box_;
    pressPos_ = pos;
    dragAxis_ = screenPerMm(face, f);
    emit changed();
    return true;
}

bool CropBoxHandles::move(QPointF pos, const ViewFrame& f, QWidget* host) {
    if (dragged_ < 0) {
        if (visible()) setHover(handleAt(pos, f), host, f);
        return false;
    }
    // The motion's component along the face normal's screen direction, in mm of that axis (the
    // projection is linear along the axis for an orthographic camera; a perspective one uses the
    // scale at the face centre when the press began).
    const double a2 = dragAxis_.x() * dragAxis_.x() + dragAxis_.y() * dragAxis_.y();
    const QPointF m = pos - pressPos_;
    const double outward = a2 > 0 ? (m.x() * dragAxis_.x() + m.y() * dragAxis_.y()) / a2 : 0.0;
    const int d = dragged_ / 2;
    CropBox b = dragStart_;
    if (dragged_ % 2) b.hi[d] = std::clamp(dragStart_.hi[d] + outward, b.lo[d], bounds_.hi[d]);
    else b.lo[d] = std::clamp(dragStart_.lo[d] - outward, bounds_.lo[d], b.hi[d]);
    if (b != box_) {
        box_ = b;
        emit changed();
        emit boxDragged(box_, true);
    }
    return true;
}

bool CropBoxHandles::release(QWidget* host) {
    if (dragged_ < 0) return false;
    dragged_ = -1;
    if (host && hovered_ < 0) host->unsetCursor();
    emit changed();
    if (box_ != dragStart_) emit boxDragged(box_, false);  // a click without a move changes nothing
    return true;
}

void CropBoxHandles::leave(QWidget* host) {
    if (dragged_ >= 0) return;
    setHover(-1, host, {});
}

void CropBoxHandles::setHover(int face, QWidget* host, const ViewFrame& f) {
    if (face == hovered_) return;
    hovered_ = face;
    if (host) {
        if (face < 0) {
            host->unsetCursor();
        } else {
            // The resize cursor nearest the face normal's screen direction.
            const QPointF a = screenPerMm(face, f);
            const double deg = std::fmod(std::atan2(-a.y(), a.x()) * 180.0 / 3.14159265358979323846 + 360.0, 180.0);
            host->setCursor(deg < 22.5 || deg >= 157.5 ? Qt::SizeHorCursor
                            : deg < 67.5                 ? Qt::SizeBDiagCursor
                            : deg < 112.5                ? Qt::SizeVerCursor
                                                         : Qt::SizeFDiagCursor);
        }
    }
    emit changed();
}

CropBoxOverlay::CropBoxOverlay(QWidget* host, CropBoxHandles* handles, std::function<ViewFrame()> frame)
    : QWidget(host), handles_(handles), frame_(std::move(frame)) {
    setObjectName("cropBoxOverlay");
    setAttribute(Qt::WA_TransparentForMouseEvents);
    setAttribute(Qt::WA_NoSystemBackground);
    setAttribute(Qt::WA_TranslucentBackground);
    host->installEventFilter(this);
    setGeometry(host->rect());
    connect(handles_, &CropBoxHandles::changed, this, qOverload<>(&QWidget::update));
    show();
}

bool CropBoxOverlay::eventFilter(QObject* watched, QEvent* e) {
    if (watched == parent() && e->type() == QEvent::Resize) setGeometry(parentWidget()->rect());
    return QWidget::eventFilter(watched, e);
}

void CropBoxOverlay::paintEvent(QPaintEvent*) {
    if (!handles_->visible()) return;
    QPainter p(this);
    handles_->paint(p, frame_());
}

}  // namespace hdrvr::viewer
