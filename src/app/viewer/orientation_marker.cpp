#include "app/viewer/orientation_marker.h"

#include "render/mpr.h"

#include <QEvent>
#include <QPainter>

#include <algorithm>

namespace hdrvr::viewer {

QRectF orientationMarkerBox(const QSize& view) {
    const double s = std::clamp(std::min(view.width(), view.height()) * 0.18, 40.0, 72.0);
    return {8, view.height() - s - 8, s, s};
}

void paintOrientationMarker(QPainter& p, const QRectF& box, const Camera& camera) {
    auto axes = orientationMarker(camera);
    std::sort(axes.begin(), axes.end(), [](const MarkerAxis& a, const MarkerAxis& b) { return a.depth < b.depth; });
    p.save();
    p.setRenderHint(QPainter::Antialiasing, true);
    QFont f = p.font();
    f.setBold(true);
    f.setPixelSize(std::max(9, int(box.width() * 0.2)));
    p.setFont(f);
    const QPointF c = box.center();
    const double r = box.width() * 0.26;
    for (const MarkerAxis& a : axes) {
        QColor col = a.letter == 'L' || a.letter == 'R' ? QColor(235, 80, 70)
                     : a.letter == 'A' || a.letter == 'P' ? QColor(90, 210, 90)
                                                          : QColor(90, 150, 255);
        if (a.depth < -0.05) col = col.darker(190);  // pointing away from the viewer
        const QPointF tip(c.x() + a.x * r, c.y() + a.y * r);
        p.setPen(QPen(col, 2));
        p.drawLine(c, tip);
        const QPointF label(c.x() + a.x * (r + f.pixelSize() * 0.6), c.y() + a.y * (r + f.pixelSize() * 0.6));
        const QRectF lr(label.x() - f.pixelSize(), label.y() - f.pixelSize(), 2.0 * f.pixelSize(), 2.0 * f.pixelSize());
        p.drawText(lr, Qt::AlignCenter, QString(QChar(a.letter)));
    }
    p.restore();
}

OrientationMarkerOverlay::OrientationMarkerOverlay(QWidget* host, std::function<Camera()> camera)
    : QWidget(host), camera_(std::move(camera)) {
    setObjectName("orientationMarker");
    setAttribute(Qt::WA_TransparentForMouseEvents);
    setAttribute(Qt::WA_NoSystemBackground);
    host->installEventFilter(this);
    setGeometry(orientationMarkerBox(host->size()).toAlignedRect());
    show();
}

bool OrientationMarkerOverlay::eventFilter(QObject* watched, QEvent* e) {
    if (watched == parent() && e->type() == QEvent::Resize) {
        setGeometry(orientationMarkerBox(parentWidget()->size()).toAlignedRect());
        raise();
    }
    return QWidget::eventFilter(watched, e);
}

void OrientationMarkerOverlay::paintEvent(QPaintEvent*) {
    QPainter p(this);
    paintOrientationMarker(p, QRectF(rect()), camera_());
}

}  // namespace hdrvr::viewer
