// MainWindow's file actions: opening a study (import dialog, built-in default), TF presets, and
// saving the luminance EXR, the preview PNG and the display outputs.
#include "app/viewer/main_window.h"

#include "app/viewer/crop_box_handles.h"

#include "app/viewer/import_dialog.h"
#include "app/viewer/query_retrieve_dialog.h"
#include "app/viewer/send_dialog.h"
#include "app/viewer/main_window_operators.h"
#include "app/viewer/output_window.h"
#include "app/viewer/preset_io.h"
#include "app/viewer/render_view.h"
#include "hdr/display/display_processor.h"
#include "hdr/io/image_io.h"
#include "core/output_set.h"
#include "hdr/display/present.h"
#include "hdr/io/present_io.h"
#include "app/resources.h"
#include "render/io/preset_json.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif

#include <QApplication>
#include <QBuffer>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QLabel>
#include <QScreen>
#include <QSplitter>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <filesystem>
#include <optional>

namespace hdrvr::viewer {

ImportDialog* MainWindow::showImport(const QString& path) {
    if (!import_) {
        import_ = new ImportDialog(this);
        connect(import_, &ImportDialog::loaded, this, &MainWindow::openVolume);
        connect(import_, &ImportDialog::failed, this, [this](const QString& m) {
            statusBar()->showMessage(m, 8000);
            restoreAfterFailedLoad();
        });
        connect(import_, &ImportDialog::loadStarted, this, &MainWindow::markLoading);
    }
    import_->show();
    import_->raise();
    if (!path.isEmpty()) import_->scan(path);
    return import_;
}

QueryRetrieveDialog* MainWindow::showQueryRetrieve() {
    if (!queryRetrieve_) {
        queryRetrieve_ = new QueryRetrieveDialog(this);
        queryRetrieve_->showPatientDetails()->setChecked(showPhi_);
        connect(queryRetrieve_, &QueryRetrieveDialog::retrieved, this, [this](const QString& folder) { showImport(folder); });
    }
    queryRetrieve_->show();
    queryRetrieve_->raise();
    return queryRetrieve_;
}

SendDialog* MainWindow::showSendToPacs() {
    if (displayed_.isNull()) {
        showError(tr("Send to PACS: nothing rendered yet"));
        return nullptr;
    }
    if (dicomInstance_.empty()) {
        showError(tr("Send to PACS: the open volume has no DICOM study on disk (the built-in phantom, NRRD, raw): nothing to file the capture in"));
        return nullptr;
    }
    dicom::SecondaryCaptureInput c;
    c.sourceInstance = dicomInstance_;
    c.parameters = {toString(op_), presetName_.isEmpty() ? std::string("custom") : presetName_.toStdString(), profile_->name(),
                    profile_->jndSteps(), exposure_};
    c.softwareVersion = "hdrvr " HDRVR_VERSION;
    // What the 3D view shows, as a standard display shows it.
    const QImage rgb = displayed_.convertToFormat(QImage::Format_RGB888);
    c.width = rgb.width();
    c.height = rgb.height();
    c.rgb.resize(static_cast<size_t>(c.width) * c.height * 3);
    for (int y = 0; y < c.height; ++y)
        std::copy_n(rgb.constScanLine(y), static_cast<size_t>(c.width) * 3, c.rgb.begin() + static_cast<std::ptrdiff_t>(y) * c.width * 3);
    if (!send_) send_ = new SendDialog(this);
    send_->setCapture(std::move(c));
    send_->show();
    send_->raise();
    return send_;
}

void MainWindow::markLoading(const QString& what) {
    // From the moment a new study starts loading, nothing of the open one may pass for it.
    controller_->cancel();
    loading_ = true;
    const QString note = tr("Loading %1…").arg(what);
    for (auto* s : slices_) s->setStale(note);
    view_->setImage(QImage(), note);
    if (glView_) glView_->setCaption(note + tr(" (the image shown is the previous study)"));
    warningsBanner_->setVisible(false);
}

void MainWindow::restoreAfterFailedLoad() {
    if (!loading_) return;
    loading_ = false;
    if (!volume_) return;
    for (auto* s : slices_) s->setVolume(volume_);
    setCrosshairPoint(cursor_);
    warningsBanner_->setVisible(!warnings_.isEmpty());
    requestRender(false);
}

void MainWindow::openDefaultVolume() {
    try {
        openVolume(std::make_shared<const LoadedSeries>(defaultVolume()));
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
}

void MainWindow::openVolume(std::shared_ptr<const LoadedSeries> series) {
    if (!series || !series->volume) return;
    loading_ = false;
    try {
        auto fields = std::make_shared<const DerivedFields>(series->volume);
        controller_->cancel();
        volume_ = series->volume;
        fields_ = fields;
        previewCost_.clear();
        patientName_ = series->patientName;
        patientId_ = series->patientId;
        seriesLabel_ = series->label;
        study_ = SceneStudy{series->input, series->selector, series->seriesUid, series->studyUid};
        dicomInstance_ = series->dicomInstance;
        tfs_.clear();
        focusRange_.reset();  // the previous study's values
        otsuFocus_.reset();
        last_.reset();
        lastFull_.reset();
        pendingImageEqualize_ = false;
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return;
    }
    // Window/level: soft tissue for HU data, the data range otherwise (render/mpr.h, as `hdrvr slices`);
    // the spin boxes and presets say HU only where the values are HU.
    const SliceWindow wl = defaultSliceWindow(*volume_);
    const QString unit = QString(" ") + sliceValueUnit(*volume_);
    for (auto* box : {windowBox_, levelBox_}) {
        box->blockSignals(true);
        box->setSuffix(volume_->values_hu ? QString(" HU") : QString(" (stored)"));
        box->setToolTip(tr("In %1").arg(sliceValueUnit(*volume_)));
        box->setRange(volume_->values_hu ? -2000 : -1e7, volume_->values_hu ? 10000 : 1e7);
        box->setMinimum(box == windowBox_ ? 1 : box->minimum());
    }
    windowBox_->setValue(wl.window);
    levelBox_->setValue(wl.level);
    for (auto* box : {windowBox_, levelBox_}) box->blockSignals(false);
    wlPresetBox_->setEnabled(volume_->values_hu);
    wlPresetBox_->setItemText(0, volume_->values_hu ? tr("Preset…") : tr("Presets: HU data only"));
    for (auto* s : slices_) {
        s->setWindowLevel({windowBox_->value(), levelBox_->value()});
        s->setVolume(volume_);  // clears its measurements
    }
    cropHandles_->setVolume(volume_);
    resetCuts();  // the previous study's cuts mean nothing here (before the crosshair: no slab follows it)
    setCrosshairPoint(volumeCentre(*volume_));
    // The new study's 3D view starts empty: never the previous study's image beside its slices.
    view_->setImage(QImage(), tr("Rendering…"));
    const auto& v = *volume_;
    QString info = QString("%1 × %2 × %3 voxels, %4 × %5 × %6 mm, values in %7")
                       .arg(v.dims[0]).arg(v.dims[1]).arg(v.dims[2])
                       .arg(v.spacing_mm[0], 0, 'g', 3).arg(v.spacing_mm[1], 0, 'g', 3).arg(v.spacing_mm[2], 0, 'g', 3)
                       .arg(unit.trimmed());
    warnings_.clear();
    for (const auto& w : series->warnings) warnings_ << QString::fromStdString(w);
    if (!warnings_.isEmpty()) {
        info += tr("\n%1 import warning(s), listed above the views").arg(warnings_.size());
        QStringList lines;
        for (const auto& w : warnings_) lines << "• " + w.toHtmlEscaped();
        warningsBanner_->setText(tr("<b>Import warnings (%1)</b> — check the images against them:<br>%2")
                                     .arg(warnings_.size()).arg(lines.join("<br>")));
    }
    warningsBanner_->setVisible(!warnings_.isEmpty());
    setWrappedText(volumeInfo_, info);
    refreshTitle();
    emit volumeOpened();
    applyInitialTf();
    // Undo starts at the study's first view, not at the states it passed through while opening.
    history_.clear();
    recordViewState();
    refreshGallery();
    // The gradient and product fields (the other operators' operands) are computed in the background,
    // so switching the operator later does not compute them on the GUI thread.
    fieldsWatcher_.waitForFinished();
    fieldsWatcher_.setFuture(QtConcurrent::run([f = fields_] {
        f->field(Operand::Gradient);
        f->field(Operand::Product);
    }));
}

void MainWindow::loadPreset(const QString& file) {
    try {
        const Preset p = hdrvr::loadPreset(file.toStdString());
        applyPreset(p);
        statusBar()->showMessage(tr("Preset '%1' loaded").arg(QString::fromStdString(p.name)), 5000);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
}

void MainWindow::applyPreset(const Preset& p) {
    op_ = p.op;
    const int i = int(p.op);  // the combo lists kOperators, which is in the enum's order
    operatorBox_->blockSignals(true);
    operatorBox_->setCurrentIndex(i);
    operatorBox_->blockSignals(false);
    tfs_[op_] = p.forDisplay(*profile_);
    focusRange_.reset();  // a preset's focus is its TF's non-zero part
    refreshFocusRangeLabel();
    if (p.context_budget_fraction) {
        budget_ = *p.context_budget_fraction * profile_->jndSteps();
        focusContext_ = true;
    } else {
        focusContext_ = false;
    }
    fcBox_->blockSignals(true);
    fcBox_->setChecked(focusContext_);
    fcBox_->blockSignals(false);
    // A preset is a whole look, as `hdrvr render --tf NAME` applies it: its reference length and its
    // shading (none when it names none).
    referenceMm_ = p.reference_mm;
    lookOp_ = p.op;
    setShading(p.shading_limit_fraction.has_value(), p.shading_limit_fraction ? p.shadingLimitJnd(*profile_) : shadingLimit_);
    presetName_ = QString::fromStdString(p.name);
    if (p.slab_mm) {  // thick-slab MIP: the slab centred on the crosshair, the reader's other cuts kept
        Cuts c = cuts_;
        c.slab = Slab{cursor_, *p.slab_mm, std::nullopt};
        setCutControls(c);
    }
    setContextBudget(budget_);  // refreshes the editor and renders
}

void MainWindow::setShading(bool on, double limitJnd) {
    shading_ = on;
    shadingLimit_ = limitJnd;
    shadingBox_->blockSignals(true);
    shadingBox_->setChecked(on);
    shadingBox_->setText(tr("Shading limited to %1 JND").arg(limitJnd, 0, 'f', 0));
    shadingBox_->blockSignals(false);
}

void MainWindow::applyInitialTf() {
    // With DVR (where the viewer starts; an operator the user chose is kept): a CT study in HU opens
    // with the clinical preset (bone and skin as shaded surfaces, resources/presets), CT in stored
    // units (its HU offset is unknown) with the DVR automatic TF; other data with defaultTf().
    if (volume_ && volume_->values_hu && op_ == Operator::Dvr) {
        std::vector<std::string> problems;
        const std::vector<PresetEntry> all = listPresets(app::presetFolders(), &problems);
        if (const PresetEntry* e = findPreset(all, app::kClinicalCtPreset)) {
            applyPreset(e->preset);
            return;
        }
    }
    // The first image of a study not opened with a preset: the defaults, whatever the last preset set.
    lookOp_.reset();
    referenceMm_ = 0;
    setShading(false, Shading{}.limit_jnd);
    presetName_.clear();
    if (volume_ && volume_->modality == "CT" && op_ == Operator::Dvr) {
        // CT in stored units (the Stanford head): the DVR automatic TF, made editable.
        refreshEditor();
        applyHistogramEqualization();
        return;
    }
    refreshEditor();
    requestRender(false);
}

void MainWindow::savePresetTo(const QString& file) {
    try {
        const bool fc = focusContext_ && fcBox_->isEnabled();
        const Preset p = makePreset(QFileInfo(file).completeBaseName().toStdString(), op_, userTf(), *profile_,
                                    fc ? std::optional<double>(budget_) : std::nullopt, referenceMm_);
        savePreset(p, file.toStdString());
        statusBar()->showMessage(tr("Preset saved to %1").arg(file), 5000);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
}

void MainWindow::saveLuminanceExr(const QString& file) {
    if (!lastFull_) return showError(tr("nothing rendered yet"));
    try {
        writeExr(file.toStdString(), lastFull_->result.luminance);
        statusBar()->showMessage(tr("Saved %1").arg(file), 5000);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
}

void MainWindow::savePreviewPng(const QString& file) {
    if (displayed_.isNull()) return showError(tr("nothing rendered yet"));
    // With measurements on the slice views: their values in the PNG's text ("Measurements", one per
    // line) and the three slice views as drawn (crosshairs, measurements) beside it as
    // <name>-slices.png.
    const QStringList lines = measurementLines();
    auto pngBytes = [](const QImage& image) {
        QByteArray bytes;
        QBuffer buffer(&bytes);
        buffer.open(QIODevice::WriteOnly);
        return image.save(&buffer, "PNG") ? bytes : QByteArray();
    };
    try {
        QImage image = displayed_;
        if (!lines.isEmpty()) image.setText("Measurements", lines.join('\n'));
        const QByteArray bytes = pngBytes(image);
        if (bytes.isEmpty()) return showError(tr("cannot encode the preview as PNG"));
        const std::filesystem::path path = file.toStdString();
        writeFileAtomically(path, std::string_view(bytes.constData(), size_t(bytes.size())));
        if (!lines.isEmpty()) {
            const QByteArray slices = pngBytes(sliceColumn_->grab().toImage());
            std::filesystem::path side = path;
            side.replace_filename(path.stem().string() + "-slices.png");
            writeFileAtomically(side, std::string_view(slices.constData(), size_t(slices.size())));
        }
    } catch (const std::exception& e) {
        return showError(QString::fromStdString(e.what()));
    }
    statusBar()->showMessage(tr("Saved %1").arg(file), 5000);
}

QString MainWindow::savePresentOutputs(const QString& dir, bool overwrite) {
    if (!lastFull_) {
        showError(tr("nothing rendered yet"));
        return {};
    }
    try {
        QApplication::setOverrideCursor(Qt::WaitCursor);
        PresentOptions o;
        o.jnd_range_map = displayProcessor(*profile_).viewerMapsJndRange();
        o.factorization = factorization_;
        const DisplayFrame frame = presentFrame(lastFull_->result.luminance, *lastFull_->profile, o);
        showDisplayCheck(frame);
        // One set, as `hdrvr present` writes it: complete or not at all, an earlier one replaced whole.
        // With the output window open, the report says what reaches its screen.
        std::optional<ScreenReport> screen;
        if (output_ && output_->isVisible()) {
            const OutputWindow* probe = output_;  // the frame it shows is this one, through its own path
            const QScreen* s = output_->screen();
            ScreenReport r;
            r.name = s ? s->name().toStdString() : std::string();
            r.depth = s ? s->depth() : 0;
            if (s) {
                r.x = s->geometry().x();
                r.y = s->geometry().y();
                r.width = s->geometry().width();
                r.height = s->geometry().height();
            }
            r.bits_reaching = std::min(probe->codeBits(), probe->screenBits());
            r.code_bits = probe->codeBits();
            r.note = bitsReachingNote(probe->codeBits(), probe->screenBits()).toStdString();
            r.dither = probe->dither();
            r.nearest = probe->nearestError();
            r.dithered = probe->ditherError();
            screen = r;
        }
        OutputSet set(dir.toStdString(), "present", overwrite);
        writeExr(set.path("luminance.exr"), lastFull_->result.luminance);
        const std::string report = writeDisplayFrame(frame, *lastFull_->profile, set.staging(), {}, screen ? &*screen : nullptr);
        set.commit();
        QApplication::restoreOverrideCursor();
        statusBar()->showMessage(tr("Display outputs written to %1 (JND error p99 %2)")
                                     .arg(dir).arg(frame.jnd_error_stats.p99, 0, 'f', 2), 8000);
        return QString::fromStdString(report);
    } catch (const std::exception& e) {
        QApplication::restoreOverrideCursor();
        showError(QString::fromStdString(e.what()));
        return {};
    }
}

}  // namespace hdrvr::viewer
