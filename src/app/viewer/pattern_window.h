#pragma once
// The full-screen test pattern of a display calibration session (calibration_window.h): the TG18-LN
// style pattern of hdr/calibration.h tg18LnPattern — a uniform surround at 20 % of the maximum DDL and
// a centred square patch at the DDL being measured, 10 % of the screen's area — with the DDL and
// the step written small in the top-left corner. The photometer reads the patch.
//
// On a screen with the display's bits (a 10-bit display on a depth-30 X screen) every DDL is drawn as
// it is, through a window made at the screen's depth (output_window.h showFullScreenOn). On a screen
// with fewer bits a DDL of a 10- or 12-bit display is drawn as its nearest 8-bit grey
// (display_image.h nearestGrey8), and the corner says so ("8 of 10 bits reach this screen"). A
// medical display driven at more bits takes its levels through its own LUT or vendor tool; the
// pattern then only places the patch.
//
// Keys: Right, Down, Page Down, Space or N: next level; Left, Up, Page Up or P: previous; digits
// (with . , e -) type a reading shown in the corner, Enter records it (readingTyped), Backspace
// deletes; Escape closes.
#include <QImage>
#include <QString>
#include <QWidget>


class QScreen;

namespace hdrvr::viewer {

class PatternWindow : public QWidget {
    Q_OBJECT
public:
    explicit PatternWindow(QWidget* parent = nullptr);
    // The level to show: `ddl` of 0 … maxDdl, step `step` (1-based) of `steps`.
    void setLevel(int ddl, int maxDdl, int step, int steps);
    // What is known about this level's reading (its value, or why it was refused), shown in the
    // corner so that a session on one screen can be run from the pattern alone.
    void setNote(const QString& note);
    int ddl() const { return ddl_; }
    int maxDdl() const { return maxDdl_; }
    // Bits per channel of the screen the window is on; whether the DDLs reach it as they are.
    int screenBits() const;
    bool exact() const;
    // The 8-bit grey the patch is drawn with where the DDLs do not reach the screen exactly.
    int patchGrey() const;
    int surroundGrey() const;
    // The corner text (DDL, step, the 8-bit note, what is being typed).
    QString cornerText() const;
    // Full screen on `screen` (output_window.h showFullScreenOn).
    void showOn(QScreen* screen);

signals:
    void nextRequested();
    void previousRequested();
    void readingTyped(QString text);

protected:
    void paintEvent(QPaintEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void resizeEvent(QResizeEvent*) override;

private:
    void rebuild();
    int ddl_ = 0, maxDdl_ = 255, step_ = 1, steps_ = 1;
    QString typed_, note_;
    QImage pattern_;
};

}  // namespace hdrvr::viewer
