// MainWindow: saved scenes (render/io/scene_json.h). The scene is taken from the very job a full
// render submits (renderJob), so it holds what decides the image and `hdrvr render --scene` can
// render the same one; opening a scene sets the same state back.
#include "app/viewer/main_window.h"

#include "app/renderers.h"
#include "app/viewer/render_view.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QStatusBar>

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

Scene MainWindow::currentScene() const {
    const RenderJob job = renderJob(false);
    Scene s;
    s.study = study_;
    s.op = job.op;
    s.tf = job.tf;
    s.preset = presetName_.toStdString();
    if (job.focusContext) {
        s.context_budget_jnd = job.focusContext->budget_jnd;
        s.focus_range = job.focusContext->focus_range;
    }
    s.bind = job.bind;
    s.camera = job.camera;
    s.renderer = rendererName().toStdString();
    s.settings = job.settings;
    s.settings.progress = {};
    s.profile = profile_->name();
    s.jnd_steps = profile_->jndSteps();
    s.factorization = toString(factorization_);
    s.tone_map = toString(toneMap_);
    s.exposure_stops = exposure_;
    s.preview_screen = screenProfile_->name();
    return s;
}

bool MainWindow::saveSceneTo(const QString& file) {
    if (!volume_) {
        showError(tr("Scene '%1' not saved: no study is open").arg(file));
        return false;
    }
    try {
        saveScene(currentScene(), file.toStdString());
    } catch (const std::exception& e) {
        showError(tr("Scene '%1' not saved: %2").arg(file, QString::fromStdString(e.what())));
        return false;
    }
    statusBar()->showMessage(tr("Scene saved to %1").arg(file), 5000);
    return true;
}

bool MainWindow::openScene(const QString& file) {
    Scene s;
    try {
        s = loadScene(file.toStdString());
        // The study first (unless it is the one open): everything else is in its patient space.
        if (!volume_ || s.study != study_) {
            QApplication::setOverrideCursor(Qt::WaitCursor);
            std::shared_ptr<const LoadedSeries> loaded;
            try {
                loaded = std::make_shared<const LoadedSeries>(sources::loadStudy(
                    s.study.path, s.study.series, s.study.seriesUid, s.study.studyUid, file.toStdString()));
            } catch (...) {
                QApplication::restoreOverrideCursor();
                throw;
            }
            QApplication::restoreOverrideCursor();
            openVolume(loaded);
            if (!volume_ || study_ != s.study) throw InputError("scene '" + file.toStdString() + "': its study did not open");
        }
        // A renderer or display profile this build or this machine lacks is named, and nothing applied.
        (void)app::renderers().find(s.renderer);
        (void)library_.load(s.profile);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return false;
    }
    if (QString::fromStdString(s.profile) != QString::fromStdString(profile_->name())) setProfile(QString::fromStdString(s.profile));
    setRenderer(QString::fromStdString(s.renderer));
    {
        const int fz = factorizationBox_->findData(QString::fromStdString(s.factorization));
        if (fz >= 0) factorizationBox_->setCurrentIndex(fz);
    }
    setToneMap(s.tone_map == "jnd-range" ? ToneMap::JndRange : ToneMap::LogLinear);
    setExposure(s.exposure_stops);
    if (!s.preview_screen.empty() && screenBox_->findText(QString::fromStdString(s.preview_screen)) >= 0)
        screenBox_->setCurrentText(QString::fromStdString(s.preview_screen));

    // The reader's choices, set without a render each; the camera below asks for the one render.
    restoringView_ = true;
    op_ = s.op;
    tfs_[op_] = s.levelsFor(profile_->jndSteps());
    const std::optional<double> budget = s.budgetFor(profile_->jndSteps());
    focusContext_ = budget.has_value();
    if (budget) budget_ = *budget;
    focusRange_ = s.focus_range;
    referenceMm_ = s.bind.reference_mm;
    lookOp_ = s.op;  // the reference length and shading belong to this operator's TF, as a preset's do
    if (kindOf(op_) == OperatorKind::Sum) {
        sumFillsBudget_ = s.bind.sum_normalization == SumNormalization::ImageMax;
        const QSignalBlocker b(sumMaxBox_);
        sumMaxBox_->setChecked(sumFillsBudget_);
    }
    setShading(s.settings.shading.enabled, s.settings.shading.limit_jnd);
    presetName_ = QString::fromStdString(s.preset);
    {
        const QSignalBlocker a(operatorBox_), b(fcBox_), c(budgetSlider_);
        operatorBox_->setCurrentIndex(int(s.op));  // the combo lists kOperators in the enum's order
        fcBox_->setChecked(focusContext_);
        budgetSlider_->setValue(int(std::lround(budget_)));
    }
    budgetLabel_->setText(tr("%1 JND").arg(budget_, 0, 'f', 0));
    // The slab follows the crosshair in the viewer: the crosshair goes to the scene's slab centre.
    if (s.settings.cuts.slab) setCrosshairPoint(s.settings.cuts.slab->centre);
    setCutControls(s.settings.cuts);
    refreshEditor();
    refreshBudget();
    refreshFocusRangeLabel();
    // The image size: the scene's, fixed (the viewer renders square images; a scene the CLI wrote may
    // not be, then its width is taken).
    fitSize_ = false;
    renderSize_ = std::clamp(s.camera.width, 32, 4096);
    refreshSizeBox();
    restoringView_ = false;
    setViewCamera(s.camera);  // the one render request (and an undo step)
    statusBar()->showMessage(tr("Scene %1 opened").arg(file), 5000);
    return true;
}

}  // namespace hdrvr::viewer
