#include "app/viewer/pattern_window.h"

#include "app/viewer/display_image.h"
#include "app/viewer/output_window.h"

#include "hdr/calibration/calibration.h"

#include <QKeyEvent>
#include <QPainter>
#include <QWindow>

namespace hdrvr::viewer {

namespace {
// The pattern's smallest size (tg18LnPattern's): below it the window shows black.
constexpr int kMinSide = 16;
// Bits of a display whose levels are 0 … maxDdl, or 0 when maxDdl is not 2^b − 1.
int bitsOfMaxDdl(int maxDdl) {
    for (int b = 1; b <= 16; ++b)
        if (maxDdl == (1 << b) - 1) return b;
    return 0;
}
}  // namespace

int PatternWindow::screenBits() const {
    return screenBitsPerChannel(windowHandle() && windowHandle()->screen() ? windowHandle()->screen() : screen());
}

bool PatternWindow::exact() const {
    const int bits = bitsOfMaxDdl(maxDdl_);
    return bits > 0 && (bits <= 8 || screenImageBits(bits, screenBits()) >= bits);
}

PatternWindow::PatternWindow(QWidget* parent) : QWidget(parent, Qt::Window | Qt::FramelessWindowHint) {
    setObjectName("calibrationPatternWindow");
    setWindowTitle(tr("hdrvr calibration pattern"));
    setAttribute(Qt::WA_OpaquePaintEvent);
    setCursor(Qt::BlankCursor);
    setFocusPolicy(Qt::StrongFocus);
}

void PatternWindow::setLevel(int ddl, int maxDdl, int step, int steps) {
    ddl_ = ddl;
    maxDdl_ = maxDdl;
    step_ = step;
    steps_ = steps;
    rebuild();
}

void PatternWindow::setNote(const QString& note) {
    note_ = note;
    update();
}

int PatternWindow::patchGrey() const { return nearestGrey8(ddl_, maxDdl_); }

// The surround level is the one tg18LnPattern draws: read from the pattern itself (its first pixel)
// rather than restated here.
int PatternWindow::surroundGrey() const {
    return nearestGrey8(int(tg18LnPattern(kMinSide, kMinSide, 0, maxDdl_).front()), maxDdl_);
}

QString PatternWindow::cornerText() const {
    QString t = tr("DDL %1 of 0–%2 · step %3/%4").arg(ddl_).arg(maxDdl_).arg(step_).arg(steps_);
    const int bits = bitsOfMaxDdl(maxDdl_);
    if (bits > 8 && exact())
        t += tr(" · drawn as DDL %1 exactly: %2").arg(ddl_).arg(bitsReachingNote(bits, screenBits()));
    else if (maxDdl_ != 255)
        t += tr(" · drawn as 8-bit grey %1 on this desktop (%2; a display with more bits is driven through its own LUT)")
                 .arg(patchGrey())
                 .arg(bits > 0 ? bitsReachingNote(bits, screenBits()) : tr("its levels are not a power of two"));
    if (!note_.isEmpty()) t += " · " + note_;
    t += typed_.isEmpty() ? tr(" · type the reading, Enter") : tr(" · reading: %1 cd/m²_").arg(typed_);
    return t;
}

void PatternWindow::showOn(QScreen* screen) {
    showFullScreenOn(this, screen);
    rebuild();  // the screen's bits decide the image
    activateWindow();
    setFocus();
}

void PatternWindow::rebuild() {
    if (width() < kMinSide || height() < kMinSide) {
        pattern_ = QImage();
    } else {
        const auto ddl = tg18LnPattern(width(), height(), ddl_, maxDdl_);
        // Where the screen has the display's bits (10-bit DDLs on a depth-30 screen) the levels go as
        // they are; otherwise each as its nearest 8-bit grey, a flat patch for the photometer.
        pattern_ = exact() ? screenImage(ddl, width(), height(), bitsOfMaxDdl(maxDdl_), screenBits(), ScreenDither::Nearest)
                           : ddlGreyImage(ddl, width(), height(), maxDdl_);
    }
    update();
}

void PatternWindow::resizeEvent(QResizeEvent*) { rebuild(); }

void PatternWindow::paintEvent(QPaintEvent*) {
    QPainter p(this);
    if (pattern_.isNull()) {
        p.fillRect(rect(), Qt::black);
        return;
    }
    p.drawImage(0, 0, pattern_);
    // Small, in the corner, well away from the patch: the photometer must not see it.
    QFont f = font();
    f.setPixelSize(std::max(9, height() / 90));
    p.setFont(f);
    const int s = surroundGrey();
    p.setPen(s < 128 ? QColor(s + 60, s + 60, s + 60) : QColor(s - 60, s - 60, s - 60));
    p.drawText(QRect(6, 4, width() / 2, f.pixelSize() * 3), Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, cornerText());
}

void PatternWindow::keyPressEvent(QKeyEvent* e) {
    const QString t = e->text();
    switch (e->key()) {
    case Qt::Key_Escape: close(); return;
    case Qt::Key_Right:
    case Qt::Key_Down:
    case Qt::Key_PageDown:
    case Qt::Key_Space:
    case Qt::Key_N: emit nextRequested(); return;
    case Qt::Key_Left:
    case Qt::Key_Up:
    case Qt::Key_PageUp:
    case Qt::Key_P: emit previousRequested(); return;
    case Qt::Key_Backspace:
        typed_.chop(1);
        update();
        return;
    case Qt::Key_Return:
    case Qt::Key_Enter:
        if (!typed_.isEmpty()) {
            const QString r = typed_;
            typed_.clear();
            update();
            emit readingTyped(r);
        }
        return;
    default: break;
    }
    if (t.size() == 1 && (t[0].isDigit() || QStringLiteral(".,eE-+").contains(t[0]))) {
        typed_ += t;
        update();
        return;
    }
    QWidget::keyPressEvent(e);
}

}  // namespace hdrvr::viewer
