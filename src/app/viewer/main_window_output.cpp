// MainWindow's display-output glue: the output and backlight windows, the display check and the
// status bar's output line, the calibration window.
#include "app/viewer/main_window.h"

#include "app/viewer/calibration_window.h"
#include "app/viewer/output_window.h"
#include "hdr/display/display_processor.h"
#include "hdr/display/present.h"

#include <QComboBox>
#include <QGuiApplication>
#include <QLabel>
#include <QScreen>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>

namespace hdrvr::viewer {

OutputWindow* MainWindow::openOutputWindow(int screenIndex) {
    if (!output_) output_ = new OutputWindow(OutputWindow::Content::Display);
    output_->setDither(outputDither_);
    output_->showOn(outputScreen(screenIndex));
    refreshOutputWindow(/*force=*/true);
    refreshOutputStatus();
    return output_;
}

// The short line in the status bar; the JND error of the dither and of the nearest level, where
// bits are lost, in its tooltip.
void MainWindow::refreshOutputStatus() {
    outputStatus_->setText(outputStatus());
    outputStatus_->setToolTip(output_ && output_->isVisible() ? output_->screenNote() : outputStatus());
}

QString MainWindow::outputStatus() const {
    if (output_ && output_->isVisible())
        return tr("Profile %1 → %2").arg(QString::fromStdString(profile_->name()), output_->screenNote(/*withErrors=*/false));
    // Not open yet: the screen F11 would open it on.
    const QScreen* s = outputScreen(QGuiApplication::screens().size() > 1 ? 1 : 0);
    const int bits = displayProcessor(*profile_).driveBits(*profile_);
    return tr("Profile %1 → output screen %2: %3")
        .arg(QString::fromStdString(profile_->name()), describeScreen(s), bitsReachingNote(bits, screenBitsPerChannel(s)));
}

OutputWindow* MainWindow::openBacklightWindow(int screenIndex) {
    if (!backlight_) backlight_ = new OutputWindow(OutputWindow::Content::Backlight);
    backlight_->showOn(outputScreen(screenIndex, /*preferFirst=*/true));
    refreshOutputWindow(/*force=*/true);
    return backlight_;
}

CalibrationWindow* MainWindow::openCalibration() {
    if (!calibration_) {
        calibration_ = new CalibrationWindow(library_.folders(), this);
        calibration_->resize(1500, 860);
        connect(calibration_, &CalibrationWindow::profileSaved, this, [this](const QString& name, const QString& file) {
            refreshProfileLists();
            statusBar()->showMessage(tr("Calibrated profile '%1' saved to %2; choose it under Display").arg(name, file), 10000);
        });
    }
    calibration_->show();
    calibration_->raise();
    calibration_->activateWindow();
    return calibration_;
}

// The display lists from the profile folders again (a calibration adds a profile), keeping the choices.
void MainWindow::refreshProfileLists() {
    for (QComboBox* box : {profileBox_, screenBox_}) {
        const QString current = box->currentText();
        box->blockSignals(true);
        box->clear();
        for (const auto& n : library_.names()) box->addItem(QString::fromStdString(n));
        box->setCurrentText(current);
        box->blockSignals(false);
    }
}

void MainWindow::refreshOutputWindow(bool force) {
    factorizationBox_->setEnabled(displayProcessor(*profile_).factorizes());
    if (!lastFull_) {
        displayCheck_->clear();
        return;
    }
    if (!force && lastFull_->id == processedId_ && factorization_ == processedMethod_) return;
    processedId_ = lastFull_->id;
    processedMethod_ = factorization_;
    if (outputWatcher_.isRunning()) {
        processingPending_ = true;  // startDisplayProcessing again when the running one ends
        return;
    }
    startDisplayProcessing();
}

void MainWindow::startDisplayProcessing() {
    // The display processing (dual-modulation factorization, PQ) runs off the GUI thread, after every
    // full render: the display check beside the output settings, and the output windows when shown.
    processingPending_ = false;
    if (!lastFull_) return;  // reset since it was asked for (a new display or renderer)
    auto out = lastFull_;
    auto profile = out->profile;
    const FactorizationMethod method = factorization_;
    QPointer<OutputWindow> win(output_), bl(backlight_);
    QPointer<MainWindow> self(this);
    outputWatcher_.setFuture(QtConcurrent::run([out, profile, method, win, bl, self] {
        try {
            PresentOptions o;
            o.jnd_range_map = displayProcessor(*profile).viewerMapsJndRange();
            o.factorization = method;
            auto frame = std::make_shared<DisplayFrame>(presentFrame(out->result.luminance, *profile, o));
            QMetaObject::invokeMethod(qApp, [win, bl, self, out, frame, profile] {
                if (win) win->setFrame(*frame, *profile);
                if (bl) bl->setFrame(*frame, *profile);
                if (self) self->refreshOutputStatus();
                if (self && self->lastFull_ == out) self->showDisplayCheck(*frame);
            });
        } catch (const std::exception&) {
        }
    }));
}

void MainWindow::showDisplayCheck(const DisplayFrame& f) {
    const auto& e = f.jnd_error_stats;
    const double clipped = 100.0 * double(f.clipped_pixels) / double(std::max(1, f.width * f.height));
    QString text = tr("p99 %1 JND, mean %2, %3 % clipped").arg(e.p99, 0, 'f', 2).arg(e.mean, 0, 'f', 2).arg(clipped, 0, 'f', 1);
    if (displayProcessor(f.kind).factorizes()) text += tr(" (%1)").arg(toString(f.factorization));
    for (const auto& w : f.warnings) text += "\n" + tr("Warning: ") + QString::fromStdString(w);
    setWrappedText(displayCheck_, text);
    displayCheck_->setStyleSheet(f.warnings.empty() ? QString() : QStringLiteral("color: #b35900;"));
}

}  // namespace hdrvr::viewer
