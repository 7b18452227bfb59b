// MainWindow's views: the 3D view (RenderView, or the hosted VTK view for the vtk-gpu renderer)
// beside the three slice views, the render requests that feed them and what they show.
#include "app/viewer/main_window.h"

#include "app/renderers.h"

#include "app/viewer/crop_box_handles.h"
#include "app/viewer/main_window_operators.h"
#include "app/viewer/preset_gallery.h"
#include "app/viewer/render_view.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#include "hdr/display/tone_map.h"
#include "render/vtk/vtk_renderer.h"
#endif

#include <QDoubleSpinBox>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSplitter>
#include <QStackedWidget>
#include <QVBoxLayout>

#include <algorithm>

namespace hdrvr::viewer {

void MainWindow::buildViews() {
    // Central: the 3D view beside the three slice views.
    auto* central = new QSplitter(Qt::Horizontal);
    view_ = new RenderView;
    cropHandles_ = new CropBoxHandles;
    cropHandles_->setParent(this);
    view_->setCropHandles(cropHandles_);
    view3d_ = new QStackedWidget;  // RenderView, or the hosted VTK view for the vtk-gpu renderer
    view3d_->addWidget(view_);
    central->addWidget(view3d_);
    auto* sliceColumn = sliceColumn_ = new QSplitter(Qt::Vertical);
    const SliceAxis axes[3] = {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal};
    for (int i = 0; i < 3; ++i) {
        slices_[i] = new SliceView(axes[i]);
        sliceColumn->addWidget(slices_[i]);
        connect(slices_[i], &SliceView::windowLevelDragged, this, [this](WindowLevel wl) {
            windowBox_->setValue(wl.window);
            levelBox_->setValue(wl.level);
        });
        // Linked MPR: a click moves the shared point (and with it the other two planes); a slice step
        // moves it along the view's normal, so the other views' reference lines follow.
        connect(slices_[i], &SliceView::pointPicked, this, [this](Vec3 p) { setCrosshairPoint(p); });
        connect(slices_[i], &SliceView::sliceChanged, this, [this, i](int index) {
            if (!volume_) return;
            cursor_ = slicePoint(*volume_, slices_[i]->axis(), index, cursor_);
            for (auto* s : slices_) s->setCrosshair(cursor_);
            crosshairMoved();
        });
        connect(slices_[i], &SliceView::measurementsChanged, this, &MainWindow::refreshMeasurements);
    }
    central->addWidget(sliceColumn);
    central->setStretchFactor(0, 3);
    central->setStretchFactor(1, 1);
    // The import warnings of the open study (all of them), above the views for as long as it is open.
    warningsBanner_ = new QLabel;
    warningsBanner_->setObjectName("importWarnings");
    warningsBanner_->setWordWrap(true);
    warningsBanner_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    warningsBanner_->setStyleSheet("QLabel { background: rgb(120, 80, 0); color: rgb(255, 235, 180); padding: 4px 8px; }");
    warningsBanner_->setVisible(false);
    auto* centre = new QWidget;
    auto* centreLayout = new QVBoxLayout(centre);
    centreLayout->setContentsMargins(0, 0, 0, 0);
    centreLayout->setSpacing(0);
    centreLayout->addWidget(warningsBanner_);
    centreLayout->addWidget(central, 1);
    setCentralWidget(centre);
    connect(view_, &RenderView::cameraChanged, this, [this](bool preview) { requestRender(preview); });
    fitTimer_ = new QTimer(this);
    fitTimer_->setSingleShot(true);
    fitTimer_->setInterval(250);
    connect(view_, &RenderView::resized, fitTimer_, qOverload<>(&QTimer::start));
    connect(fitTimer_, &QTimer::timeout, this, [this] {
        if (!fitSize_) return;
        const int side = fittedRenderSize(*view_);
        if (side == renderSize_) return;
        renderSize_ = side;
        refreshSizeBox();
        requestRender(false);
    });
}

int MainWindow::previewSize() const {
    const int cap = std::max(32, renderSize_ / 3);
    const auto it = previewCost_.find(op_);
    if (it == previewCost_.end() || !(it->second > 0)) return cap;
    return std::clamp(int(std::sqrt(kPreviewBudgetS / it->second)), 32, cap);
}

SliceView* MainWindow::sliceView(SliceAxis a) const { return slices_[static_cast<int>(a)]; }

void MainWindow::setSliceConvention(SliceConvention c) {
    for (auto* s : slices_) s->setConvention(c);
    if (neuroAction_ && neuroAction_->isChecked() != (c == SliceConvention::Neurological))
        neuroAction_->setChecked(c == SliceConvention::Neurological);
}

void MainWindow::requestRender(bool preview) {
    if (!fields_) return;
    if (!tfs_.count(op_)) tfs_[op_] = defaultTf(op_);
    if (!preview) recordViewState();
    bool hosted = false;
    RenderJob job = renderJob(preview, &hosted);
    const int quick = previewSize();
    if (!preview && !hosted && quick < renderSize_) {
        LeadPass lead{job.camera, renderSettings(true)};
        lead.camera.width = lead.camera.height = quick;
        job.lead = lead;
    }
    controller_->submit(std::move(job));
    cancelButton_->setEnabled(true);
    if (gallery_) gallery_->setCurrentPreset(presetName_);  // the gallery highlights the look shown
}

RenderJob MainWindow::renderJob(bool preview, bool* hostedOut) const {
    RenderJob job;
    job.fields = fields_;
    job.profile = profile_;
    job.op = op_;
    const auto tf = tfs_.find(op_);
    job.tf = tf != tfs_.end() ? tf->second : defaultTf(op_);
    job.preview = preview;
    job.bind.reference_mm = referenceMm_;
    if (sumFillsBudget_ && kindOf(op_) == OperatorKind::Sum) job.bind.sum_normalization = SumNormalization::ImageMax;
    if (focusContext_ && kindOf(op_) != OperatorKind::Max && operandOf(op_) == Operand::Value) {
        FocusContextOptions fc;
        fc.budget_jnd = budget_;
        fc.focus_range = focusRange_;
        job.focusContext = fc;
    }
    const bool hosted = hostedViewActive();
    job.camera = viewCamera();
    // Level of detail: a smaller image (previewSize) and a 4× coarser step while interacting, and
    // before every full frame the CPU renders (a change of operator, display, zoom or size shows
    // something at once). The hosted view draws its own level-of-detail frames and shows the
    // worker's full-quality frame itself, so that one is rendered at the view's own size (and is what
    // is saved and presented).
    const int quick = previewSize();
    if (!hosted || preview) job.camera.width = job.camera.height = preview ? quick : renderSize_;
    job.settings = renderSettings(preview);
    if (hostedOut) *hostedOut = hosted;
    return job;
}

void MainWindow::onRendered(std::shared_ptr<const RenderOutput> out) {
    last_ = out;
    if (!out->preview) lastFull_ = out;
    if (out->preview && out->error.empty() && out->result.luminance.pixels() > 0)
        previewCost_[out->op] = out->seconds / double(out->result.luminance.pixels());
    progress_->setVisible(false);
    cancelButton_->setEnabled(controller_->busy());
    view_->setProgress(-1);
    lastError_.clear();
    const auto& r = out->result;
    setWrappedText(renderInfo_, tr("%1 %2 %3×%4 px, %5 s%6%7")
                             .arg(QString::fromStdString(out->renderer), out->preview ? tr("preview") : tr("full"))
                             .arg(r.luminance.width).arg(r.luminance.height)
                             .arg(out->seconds, 0, 'f', 3)
                             .arg(out->reusedMaxima ? tr(" (TF on projected maxima)") : QString())
                             .arg(r.clipped_pixels ? tr(", %1 px clipped").arg(r.clipped_pixels) : QString()));
    if (pendingImageEqualize_ && !out->preview && kindOf(out->op) == OperatorKind::Max && out->op == op_) {
        applyHistogramEqualization();  // re-renders with the equalized TF (on the maxima just projected)
        return;
    }
    refreshDisplayed();
    refreshOutputWindow();
    emit imageUpdated(out->preview);
}

RenderSettings MainWindow::renderSettings(bool preview) const {
    RenderSettings s = fullQualitySettings(kindOf(op_));
    if (preview) {
        s.step_voxels = 2.0;
        s.cubic_cells = false;
    }
    s.shading.enabled = shading_;
    s.cuts = cuts_;
    s.shading.limit_jnd = shadingLimit_;
    return s;
}

bool MainWindow::hostedViewActive() const {
#ifdef HDRVR_VIEWER_VTK
    return glView_ && view3d_->currentWidget() == glView_;
#else
    return false;  // no hosted view without VTK
#endif
}

void MainWindow::useHostedView(bool on) {
#ifdef HDRVR_VIEWER_VTK
    if (on && !glView_) {
        glView_ = new VtkGlView;
        glView_->setDeferFullQuality(true);  // full quality comes from the render worker (off the GUI thread)
        glView_->setCropHandles(cropHandles_);
        view3d_->addWidget(glView_);
        connect(glView_, &VtkGlView::cameraChanged, this, [this](bool preview) {
            if (preview) return;  // the hosted view draws its own level-of-detail frames
            // The float result for saving and the output window; the view already shows this camera
            // with the tables it has when no other render is pending.
            const bool sceneCurrent = !controller_->busy() && last_ && last_->id == controller_->latestId();
            requestRender(false);
            if (sceneCurrent) hostedCameraJob_ = controller_->latestId();
        });
    }
    if (!glView_ || on == hostedViewActive()) return;
    if (on) {
        glView_->setCamera(view_->camera());
        hostedSceneId_ = 0;
        view3d_->setCurrentWidget(glView_);
        refreshHostedView();
    } else {
        view_->blockSignals(true);
        view_->setCamera(glView_->camera());
        view_->blockSignals(false);
        view3d_->setCurrentWidget(view_);
    }
#else
    (void)on;
#endif
}

void MainWindow::refreshHostedView() {
#ifdef HDRVR_VIEWER_VTK
    if (!hostedViewActive()) return;
    glView_->setDisplay(screenProfile_, toneMap_, exposure_);
    if (!last_ || !fields_ || last_->id == hostedSceneId_) return;
    hostedSceneId_ = last_->id;
    try {
        // A job for a new camera only (the view already has its tables) needs no new scene.
        if (last_->id != hostedCameraJob_) glView_->setScene(fields_, last_->tables, renderSettings(false), last_->preview);
        // The worker's full-quality frame of the GPU path is the hosted view's full-quality frame.
        if (!last_->preview && last_->error.empty() && last_->renderer == kVtkGpuName)
            glView_->showResult(last_->result, last_->camera);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
#endif
}

void MainWindow::refreshDisplayed() {
    refreshHostedView();
    if (!last_) return;
    const auto& r = last_->result;
    displayed_ = previewImage(r.luminance, r.a_star, r.b_star, *screenProfile_, toneMap_, exposure_);
    const auto [lo, hi] = finiteRange(r.luminance);
    const QString caption = tr("%1 · %2\n%3–%4 cd/m² · %5%6")
                                .arg(operatorTitle(last_->op), QString::fromStdString(last_->profile->name()))
                                .arg(lo, 0, 'g', 3).arg(hi, 0, 'g', 4)
                                .arg(toneMap_ == ToneMap::LogLinear
                                         ? tr("log-linear %1%2 stops").arg(exposure_ > 0 ? "+" : "").arg(exposure_)
                                         : tr("JND range"))
                                .arg(last_->preview ? tr(" · preview") : QString());
    view_->setImage(displayed_, caption);
#ifdef HDRVR_VIEWER_VTK
    if (glView_) glView_->setCaption(caption);
#endif
}

}  // namespace hdrvr::viewer

