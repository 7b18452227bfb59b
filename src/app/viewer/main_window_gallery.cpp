// MainWindow's preset gallery (Presets → Gallery…): the dock, the render of a preset's thumbnail,
// and the restarts that keep its thumbnails those of the open study on the current display.
#include "app/viewer/main_window.h"

#include "app/resources.h"
#include "app/viewer/preset_gallery.h"
#include "app/viewer/render_view.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif

#include <QDockWidget>

namespace hdrvr::viewer {

Camera MainWindow::viewCamera() const {
#ifdef HDRVR_VIEWER_VTK
    if (hostedViewActive()) return glView_->camera();
#endif
    return view_->camera();
}

RenderJob MainWindow::presetJob(const Preset& p, int pixels) const {
    RenderJob job;
    job.fields = fields_;
    job.profile = profile_;
    job.op = p.op;
    job.tf = p.forDisplay(*profile_);
    job.bind.reference_mm = p.reference_mm;
    if (sumFillsBudget_ && kindOf(p.op) == OperatorKind::Sum) job.bind.sum_normalization = SumNormalization::ImageMax;
    if (p.context_budget_fraction && kindOf(p.op) != OperatorKind::Max && operandOf(p.op) == Operand::Value) {
        FocusContextOptions fc;
        fc.budget_jnd = std::min(*p.context_budget_fraction * profile_->jndSteps(), double(profile_->jndSteps() - 1));
        job.focusContext = fc;
    }
    job.camera = viewCamera();
    job.camera.width = job.camera.height = pixels;
    // A thumbnail is small: the preview step (2 voxels) would band the surfaces it is meant to show,
    // 1 voxel keeps them and the whole gallery within a few seconds.
    job.settings.step_voxels = 1.0;
    job.settings.shading.enabled = p.shading_limit_fraction.has_value();
    if (p.shading_limit_fraction) job.settings.shading.limit_jnd = p.shadingLimitJnd(*profile_);
    job.settings.cuts = cuts_;
    if (p.slab_mm) job.settings.cuts.slab = Slab{cursor_, *p.slab_mm, std::nullopt};
    return job;
}

PresetGallery* MainWindow::openPresetGallery() {
    if (!gallery_) {
        gallery_ = new PresetGallery;
        galleryDock_ = new QDockWidget(tr("Preset gallery"), this);
        galleryDock_->setObjectName("presetGalleryDock");
        galleryDock_->setWidget(gallery_);
        galleryDock_->setMinimumWidth(2 * (PresetGallery::kThumbnailPixels + 64) + 40);  // two columns
        addDockWidget(Qt::RightDockWidgetArea, galleryDock_);
        connect(gallery_, &PresetGallery::presetChosen, this, [this](const QString& file) { loadPreset(file); });
        connect(galleryDock_, &QDockWidget::visibilityChanged, this, [this](bool visible) {
            if (visible && galleryStale_) refreshGallery();
            if (!visible) gallery_->cancel();  // a hidden gallery costs nothing; it restarts when shown
            if (!visible) galleryStale_ = true;
        });
    }
    galleryDock_->show();
    galleryDock_->raise();
    if (galleryStale_) refreshGallery();
    return gallery_;
}

void MainWindow::refreshGallery() {
    galleryStale_ = true;
    if (!gallery_ || !galleryDock_->isVisible() || !fields_) return;
    galleryStale_ = false;
    // The view as it is now: every thumbnail of a pass seen the same way, whatever the reader does
    // while it renders.
    gallery_->restart(listPresets(app::presetFolders()),
                      [this, camera = viewCamera(), cuts = cuts_](const Preset& p) {
                          RenderJob job = presetJob(p, PresetGallery::kThumbnailPixels);
                          job.camera = camera;
                          job.camera.width = job.camera.height = PresetGallery::kThumbnailPixels;
                          const auto slab = job.settings.cuts.slab;
                          job.settings.cuts = cuts;
                          if (p.slab_mm) job.settings.cuts.slab = slab;
                          return job;
                      },
                      GalleryTone{screenProfile_, toneMap_, exposure_});
    gallery_->setCurrentPreset(presetName_);
}

void MainWindow::refreshGalleryTone() {
    if (gallery_) gallery_->setTone(GalleryTone{screenProfile_, toneMap_, exposure_});
}

}  // namespace hdrvr::viewer
