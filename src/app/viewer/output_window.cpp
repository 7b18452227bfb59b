#include "app/viewer/output_window.h"

#include "app/viewer/display_image.h"

#include <QGuiApplication>
#include <QKeyEvent>
#include <QPainter>
#include <QScreen>
#include <QWindow>

namespace hdrvr::viewer {

QScreen* outputScreen(int index, bool preferFirst) {
    const auto screens = QGuiApplication::screens();
    if (index >= 0 && index < screens.size()) return screens[index];
    if (screens.isEmpty()) return nullptr;
    return preferFirst ? screens.front() : screens.back();
}

void showFullScreenOn(QWidget* window, QScreen* screen) {
    if (screen) {
        if (!window->windowHandle()) window->winId();  // creates the native window (QWidget::create is protected)
        window->windowHandle()->setScreen(screen);
        window->setGeometry(screen->geometry());
    }
    window->showFullScreen();
    window->raise();
}

OutputWindow::OutputWindow(Content content, QWidget* parent)
    : QWidget(parent, Qt::Window | Qt::FramelessWindowHint), content_(content) {
    setWindowTitle(content == Content::Display ? tr("hdrvr output") : tr("hdrvr backlight"));
    setAttribute(Qt::WA_OpaquePaintEvent);
    setCursor(Qt::BlankCursor);
}

void OutputWindow::setFrame(const DisplayFrame& frame, const DisplayProfile& profile) {
    backlight_ = frame.kind == DisplayKind::DualModulation && profile.spec().backlight
                     ? backlightImage(frame, profile.spec().backlight->drive_bits)
                     : QImage();
    image_ = content_ == Content::Display ? outputImage(frame) : backlight_;
    update();
}

void OutputWindow::setShowBacklightInset(bool on) {
    inset_ = on;
    update();
}

void OutputWindow::showOn(QScreen* screen) { showFullScreenOn(this, screen); }

void OutputWindow::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    if (image_.isNull()) return;
    // 1:1 pixels, centred: the drive values reach the display unchanged.
    const QPoint at((width() - image_.width()) / 2, (height() - image_.height()) / 2);
    p.drawImage(at, image_);
    if (inset_ && !backlight_.isNull()) p.drawImage(QRect(0, 0, backlight_.width() * 4, backlight_.height() * 4), backlight_);
}

void OutputWindow::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_Escape) close();
    else QWidget::keyPressEvent(e);
}

}  // namespace hdrvr::viewer
