#pragma once
// The full-screen output window for an HDR display: shows the display-profile output of the current
// render 1:1 (no scaling, no colour management): the panel drive image for dual modulation (the
// backlight drive values go to backlight.png with the present outputs, and are shown in a corner
// inset when asked), PQ code values for HDR10 (10 bits per channel), drive levels for sdr.
// Escape closes it.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "hdr/display_profile.h"
#include "hdr/present.h"
#endif

#include <QImage>
#include <QWidget>

class QScreen;

namespace hdrvr::viewer {

// The screen to put a full-screen window on: QGuiApplication::screens()[index] when the index is
// valid, otherwise the last screen (an output display is usually the last one attached) or, with
// preferFirst, the first; nullptr only when there is no screen at all.
QScreen* outputScreen(int index, bool preferFirst = false);
// Moves `window` (a top-level widget) to `screen` and shows it full screen there (windowed at the
// screen's size where the platform has no full-screen state, e.g. Xvfb without a window manager).
void showFullScreenOn(QWidget* window, QScreen* screen);

class OutputWindow : public QWidget {
    Q_OBJECT
public:
    // Display: what the display's panel (or PQ / sdr input) gets. Backlight: a dual-modulation
    // display's backlight drive values at the backlight's own raster (for a projector backlight, the
    // projector's screen; for an LED grid, a controller that reads the grid from a screen).
    enum class Content { Display, Backlight };
    explicit OutputWindow(Content content = Content::Display, QWidget* parent = nullptr);
    Content content() const { return content_; }
    void setFrame(const DisplayFrame& frame, const DisplayProfile& profile);
    const QImage& image() const { return image_; }
    const QImage& backlight() const { return backlight_; }
    void setShowBacklightInset(bool on);
    // Moves to `screen` and goes full screen there (windowed at the screen's size where the platform
    // has no full-screen state, e.g. Xvfb without a window manager).
    void showOn(QScreen* screen);

protected:
    void paintEvent(QPaintEvent*) override;
    void keyPressEvent(QKeyEvent*) override;

private:
    Content content_;
    QImage image_, backlight_;
    bool inset_ = false;
};

}  // namespace hdrvr::viewer
