#include "app/viewer/output_window.h"

#include "app/viewer/display_image.h"

#include "hdr/display/display_processor.h"

#include <QGuiApplication>
#include <QKeyEvent>
#include <QPainter>
#include <QScreen>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWindow>

#include <algorithm>

namespace hdrvr::viewer {

QScreen* outputScreen(int index, bool preferFirst) {
    const auto screens = QGuiApplication::screens();
    if (index >= 0 && index < screens.size()) return screens[index];
    if (screens.isEmpty()) return nullptr;
    return preferFirst ? screens.front() : screens.back();
}

void showFullScreenOn(QWidget* window, QScreen* screen) {
    if (!window->windowHandle()) {
        // The xcb platform picks the window's visual from the default surface format at creation;
        // the viewer's is 8 bits per channel with alpha (vtk_gl_view.cpp, for the hosted VTK view),
        // which gives a depth-24/32 visual even on a depth-30 screen. Measured under Xvfb depth 30:
        // a ramp of all 1024 codes came back with 768 codes wrong that way, and exact with this.
        const QSurfaceFormat saved = QSurfaceFormat::defaultFormat();
        QSurfaceFormat f = saved;
        const int bits = screenBitsPerChannel(screen ? screen : QGuiApplication::primaryScreen());
        f.setRedBufferSize(bits);
        f.setGreenBufferSize(bits);
        f.setBlueBufferSize(bits);
        f.setAlphaBufferSize(0);
        QSurfaceFormat::setDefaultFormat(f);
        window->winId();  // creates the native window (QWidget::create is protected)
        QSurfaceFormat::setDefaultFormat(saved);
    }
    if (screen) {
        if (!window->windowHandle()) window->winId();  // creates the native window (QWidget::create is protected)
        window->windowHandle()->setScreen(screen);
        window->setGeometry(screen->geometry());
    }
    window->showFullScreen();
    window->raise();
}

QString describeScreen(const QScreen* screen) {
    if (!screen) return QObject::tr("no screen");
    const QRect g = screen->geometry();
    return QObject::tr("“%1” %2×%3+%4+%5, depth %6")
        .arg(screen->name().isEmpty() ? QObject::tr("(unnamed)") : screen->name())
        .arg(g.width()).arg(g.height()).arg(g.x()).arg(g.y()).arg(screen->depth());
}

OutputWindow::OutputWindow(Content content, QWidget* parent)
    : QWidget(parent, Qt::Window | Qt::FramelessWindowHint), content_(content) {
    setWindowTitle(content == Content::Display ? tr("hdrvr output") : tr("hdrvr backlight"));
    setAttribute(Qt::WA_OpaquePaintEvent);
    setCursor(Qt::BlankCursor);
    temporal_ = new QTimer(this);
    connect(temporal_, &QTimer::timeout, this, [this] {
        ++frame_;
        image_ = screenImage(codes_, width_, height_, codeBits_, screenBits_, dither_, frame_);
        update();
    });
}

void OutputWindow::setFrame(const DisplayFrame& frame, const DisplayProfile& profile) {
    backlight_ = displayProcessor(frame.kind).factorizes() && profile.spec().backlight
                     ? backlightImage(frame, *profile.spec().backlight, screenBits_)
                     : QImage();
    if (content_ == Content::Backlight) {
        codes_.clear();
        image_ = backlight_;
        nearestError_.reset();
        ditherError_.reset();
        update();
        return;
    }
    setCodes(frame.panel_drive, frame.width, frame.height, driveBits(frame, profile), driveLuminance(frame.kind, profile));
}

void OutputWindow::setCodes(std::vector<std::uint16_t> codes, int width, int height, int codeBits,
                            std::function<double(double)> codeToCdM2) {
    codeToCdM2_ = std::move(codeToCdM2);
    codes_ = std::move(codes);
    width_ = width;
    height_ = height;
    codeBits_ = codeBits;
    rebuild();
}

void OutputWindow::setDither(ScreenDither dither) {
    dither_ = dither;
    rebuild();
}

void OutputWindow::rebuild() {
    if (windowHandle() && windowHandle()->screen()) screenBits_ = screenBitsPerChannel(windowHandle()->screen());
    else screenBits_ = screenBitsPerChannel(screen());
    nearestError_.reset();
    ditherError_.reset();
    if (codes_.empty()) {
        image_ = QImage();
        update();
        return;
    }
    image_ = screenImage(codes_, width_, height_, codeBits_, screenBits_, dither_, frame_);
    const int bits = screenImageBits(codeBits_, screenBits_);
    const bool moving = dither_ == ScreenDither::OrderedTemporal && bits < codeBits_;
    if (moving && !temporal_->isActive()) {
        const QScreen* s = windowHandle() && windowHandle()->screen() ? windowHandle()->screen() : screen();
        temporal_->start(int(1000.0 / std::max(1.0, s ? s->refreshRate() : 60.0)));
    } else if (!moving) {
        temporal_->stop();
    }
    if (bits < codeBits_ && codeToCdM2_ && !image_.isNull()) {
        try {
            nearestError_ = screenLevelError(codes_, toScreenLevels(codes_, width_, height_, codeBits_, bits, ScreenDither::Nearest),
                                             width_, height_, codeBits_, bits, codeToCdM2_);
            ditherError_ = screenLevelError(codes_, toScreenLevels(codes_, width_, height_, codeBits_, bits, dither_), width_,
                                            height_, codeBits_, bits, codeToCdM2_);
        } catch (const std::exception&) {  // sizes checked above; nothing to report otherwise
        }
    }
    update();
}

QString OutputWindow::screenNote(bool withErrors) const {
    const QScreen* s = windowHandle() && windowHandle()->screen() ? windowHandle()->screen() : screen();
    QString t = tr("Output screen %1: %2").arg(describeScreen(s), bitsReachingNote(codeBits_, screenBits_));
    if (screenImageBits(codeBits_, screenBits_) >= codeBits_ || codes_.empty()) return t;
    t += dither_ == ScreenDither::Nearest ? tr(" — nearest level") : tr(" — %1 dither").arg(toString(dither_));
    if (withErrors && nearestError_ && ditherError_)
        t += tr(": JND error per %1×%1 box mean %2, max %3; per pixel mean %4, max %5 (nearest level: box mean %6, max %7)")
                 .arg(kDitherPeriod)
                 .arg(ditherError_->box.mean, 0, 'f', 2).arg(ditherError_->box.max, 0, 'f', 2)
                 .arg(ditherError_->pixel.mean, 0, 'f', 2).arg(ditherError_->pixel.max, 0, 'f', 2)
                 .arg(nearestError_->box.mean, 0, 'f', 2).arg(nearestError_->box.max, 0, 'f', 2);
    return t;
}

void OutputWindow::setShowBacklightInset(bool on) {
    inset_ = on;
    update();
}

void OutputWindow::showOn(QScreen* screen) {
    showFullScreenOn(this, screen);
    rebuild();  // the screen's bits decide the image
}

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
