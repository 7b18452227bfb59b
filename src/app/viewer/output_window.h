#pragma once
// The full-screen output window for an HDR display: shows the display-profile output of the current
// render 1:1 (no scaling, no colour management): the panel drive image for dual modulation (the
// backlight drive values go to backlight.png with the present outputs, and are shown in a corner
// inset when asked), PQ code values for HDR10 (10 bits per channel), drive levels for sdr.
// Escape closes it.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "hdr/display/display_profile.h"
#include "hdr/display/present.h"
#include "hdr/display/screen_levels.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>
#endif

#include <QImage>
#include <QString>
#include <QWidget>

class QScreen;
class QTimer;

namespace hdrvr::viewer {

// The screen to put a full-screen window on: QGuiApplication::screens()[index] when the index is
// valid, otherwise the last screen (an output display is usually the last one attached) or, with
// preferFirst, the first; nullptr only when there is no screen at all.
QScreen* outputScreen(int index, bool preferFirst = false);
// Moves `window` (a top-level widget) to `screen` and shows it full screen there (windowed at the
// screen's size where the platform has no full-screen state, e.g. Xvfb without a window manager).
// The native window is made with the screen's own bits per channel (10 on a depth-30 X screen):
// created under the viewer's default surface format (8 bits, for the hosted VTK view) it would get
// an 8-bit visual, and the server would widen 8 bits to 10 (v·4 + v/64) — two bits lost.
void showFullScreenOn(QWidget* window, QScreen* screen);
// What is known about a screen, for a status line: "NAME 1920×1080+0+0, depth 30".
QString describeScreen(const QScreen* screen);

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
    // Shows drive codes directly (a drive image read from a file): width × height, codeBits each;
    // `codeToCdM2` (display_image.h driveLuminance), when given, for the JND error of lost bits.
    void setCodes(std::vector<std::uint16_t> codes, int width, int height, int codeBits,
                  std::function<double(double)> codeToCdM2 = {});
    const QImage& image() const { return image_; }
    // Where the screen has fewer bits than the codes: how the lost bits are spent (default ordered).
    void setDither(ScreenDither dither);
    ScreenDither dither() const { return dither_; }
    // Bits per channel of the screen the window is on, and of the codes it shows.
    int screenBits() const { return screenBits_; }
    int codeBits() const { return codeBits_; }
    // "8 of 10 bits reach this screen" and, where bits are lost, the dither and (withErrors) the JND
    // error of both choices; with the screen's name, geometry and depth.
    QString screenNote(bool withErrors = true) const;
    // The JND error of nearest and of the dither where bits are lost (nullopt where they all arrive).
    const std::optional<ScreenLevelError>& nearestError() const { return nearestError_; }
    const std::optional<ScreenLevelError>& ditherError() const { return ditherError_; }
    const QImage& backlight() const { return backlight_; }
    void setShowBacklightInset(bool on);
    // Moves to `screen` and goes full screen there (windowed at the screen's size where the platform
    // has no full-screen state, e.g. Xvfb without a window manager).
    void showOn(QScreen* screen);

protected:
    void paintEvent(QPaintEvent*) override;
    void keyPressEvent(QKeyEvent*) override;

private:
    void rebuild();
    Content content_;
    QImage image_, backlight_;
    bool inset_ = false;
    std::vector<std::uint16_t> codes_;
    int width_ = 0, height_ = 0, codeBits_ = 8, screenBits_ = 8;
    ScreenDither dither_ = ScreenDither::Ordered;
    std::function<double(double)> codeToCdM2_;
    std::optional<ScreenLevelError> nearestError_, ditherError_;
    // ordered-temporal: the frame the dither pattern is at, moved on at the screen's refresh rate.
    int frame_ = 0;
    QTimer* temporal_ = nullptr;
};

}  // namespace hdrvr::viewer
