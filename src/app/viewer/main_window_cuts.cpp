// MainWindow's cuts: the Cuts dock (a crop box in patient mm with Reset, clip planes placed at the
// slice views' planes through the crosshair, a thick slab perpendicular to the viewing direction or
// parallel to a slice view's plane) and the cuts every render takes (render/cuts.h). The crop box's
// extent is drawn on the slice views, the box with its face handles in the 3D view.
#include "app/viewer/main_window.h"

#include "app/viewer/crop_box_handles.h"
#include "app/viewer/render_view.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>

namespace hdrvr::viewer {

void MainWindow::buildCutsDock() {
    auto* panel = new QWidget;
    auto* layout = new QVBoxLayout(panel);
    cropCheck_ = new QCheckBox(tr("Crop box (mm, LPS)"));
    cropCheck_->setObjectName("cropCheck");
    auto* cropRow = new QHBoxLayout;
    cropRow->addWidget(cropCheck_);
    showCropCheck_ = new QCheckBox(tr("Show in 3D (B)"));
    showCropCheck_->setObjectName("showCropBox");
    showCropCheck_->setToolTip(tr("Draw the crop box in the 3D view with a handle on each face: drag a handle to "
                                  "move that face"));
    cropRow->addWidget(showCropCheck_);
    layout->addLayout(cropRow);
    connect(showCropCheck_, &QCheckBox::toggled, this, [this](bool on) { setCropBoxShown(on); });
    auto* grid = new QGridLayout;
    const char* axes[3] = {"x (R→L)", "y (A→P)", "z (I→S)"};
    for (int d = 0; d < 3; ++d) {
        grid->addWidget(new QLabel(tr(axes[d])), d, 0);
        for (int side = 0; side < 2; ++side) {
            auto* box = new QDoubleSpinBox;
            box->setObjectName(QString("crop%1%2").arg(QChar("xyz"[d])).arg(side ? "Hi" : "Lo"));
            box->setDecimals(1);
            box->setSingleStep(5);
            box->setRange(-1e4, 1e4);
            box->setSuffix(" mm");
            cropBoxes_[2 * d + side] = box;
            grid->addWidget(box, d, 1 + side);
            connect(box, &QDoubleSpinBox::valueChanged, this, [this, d, side](double v) {
                // The other end follows, so the box is never empty.
                QDoubleSpinBox* other = cropBoxes_[2 * d + 1 - side];
                if (side == 0 ? other->value() < v : other->value() > v) other->setValue(v);
                if (cropCheck_->isChecked()) refreshCuts(true);
                else showCuts(cuts_);  // the box in the 3D view follows
            });
        }
    }
    layout->addLayout(grid);
    connect(cropCheck_, &QCheckBox::toggled, this, [this] { refreshCuts(); });
    auto* clipRow = new QHBoxLayout;
    clipRow->addWidget(new QLabel(tr("Clip at")));
    for (SliceAxis a : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal}) {
        auto* b = new QPushButton(tr(a == SliceAxis::Axial ? "Axial" : a == SliceAxis::Coronal ? "Coronal" : "Sagittal"));
        b->setObjectName(QString("clipAt%1").arg(toString(a)));
        b->setToolTip(tr("Keep the side of this slice view's plane through the crosshair its normal points to "
                         "(axial: superior, coronal: posterior, sagittal: left); Shift+click keeps the other side"));
        connect(b, &QPushButton::clicked, this, [this, a] {
            clipAtSlicePlane(a, QGuiApplication::keyboardModifiers() & Qt::ShiftModifier);
        });
        clipRow->addWidget(b);
    }
    layout->addLayout(clipRow);
    auto* slabRow = new QHBoxLayout;
    slabRow->addWidget(new QLabel(tr("Slab")));
    slabBox_ = new QDoubleSpinBox;
    slabBox_->setObjectName("slabThickness");
    slabBox_->setRange(0, 500);
    slabBox_->setDecimals(1);
    slabBox_->setSuffix(" mm");
    slabBox_->setSpecialValueText(tr("off"));
    slabBox_->setToolTip(tr("A thick slab centred on the crosshair (0: off)"));
    connect(slabBox_, &QDoubleSpinBox::valueChanged, this, [this] { refreshCuts(true); });
    slabRow->addWidget(slabBox_, 1);
    slabPlaneBox_ = new QComboBox;
    slabPlaneBox_->setObjectName("slabPlane");
    slabPlaneBox_->addItems({tr("⟂ view direction"), tr("∥ axial"), tr("∥ coronal"), tr("∥ sagittal")});
    slabPlaneBox_->setToolTip(tr("The slab follows the camera (perpendicular to the viewing direction) or lies parallel "
                                 "to a slice view's plane; centred on the crosshair either way"));
    connect(slabPlaneBox_, &QComboBox::activated, this, [this](int i) {
        setSlabPlane(i <= 0 ? std::nullopt : std::optional<SliceAxis>(SliceAxis(i - 1)));
    });
    slabRow->addWidget(slabPlaneBox_, 1);
    layout->addLayout(slabRow);
    cutsInfo_ = new QLabel;
    cutsInfo_->setObjectName("cutsInfo");
    cutsInfo_->setWordWrap(true);
    layout->addWidget(cutsInfo_);
    auto* reset = new QPushButton(tr("Reset cuts"));
    reset->setObjectName("resetCuts");
    connect(reset, &QPushButton::clicked, this, [this] { resetCuts(); });
    layout->addWidget(reset);
    layout->addStretch(1);
    cutsSettle_ = new QTimer(this);
    cutsSettle_->setSingleShot(true);
    cutsSettle_->setInterval(RenderView::settleMs);
    connect(cutsSettle_, &QTimer::timeout, this, [this] {
        // A render in flight (the preview of the last change, slow on a loaded machine) is shown
        // first: a full request now would cancel it and leave the old image up until the full frame.
        if (controller_->busy()) return cutsSettle_->start();
        if (volume_) requestRender(false);
    });
    connect(cropHandles_, &CropBoxHandles::boxDragged, this, [this](CropBox b, bool dragging) {
        for (auto* box : cropBoxes_) box->blockSignals(true);
        for (int d = 0; d < 3; ++d) {
            cropBoxes_[2 * d]->setValue(b.lo[d]);
            cropBoxes_[2 * d + 1]->setValue(b.hi[d]);
        }
        for (auto* box : cropBoxes_) box->blockSignals(false);
        {
            const QSignalBlocker block(cropCheck_);
            cropCheck_->setChecked(true);  // moving a face means cutting there
        }
        // While the handle moves: previews, the full frame when it rests; on release at once.
        refreshCuts(dragging);
    });
    auto* dock = new QDockWidget(tr("Cuts"), this);
    dock->setObjectName("cutsDock");
    dock->setWidget(panel);
    // A tab beside the Measurements dock: the views keep their size.
    auto* measurements = findChild<QDockWidget*>("measurementsDock");
    addDockWidget(Qt::LeftDockWidgetArea, dock);
    if (measurements) {
        tabifyDockWidget(measurements, dock);
        measurements->raise();
    }
}

void MainWindow::setCropBoxShown(bool on) {
    cropHandles_->setVisible(on);
    const QSignalBlocker a(showCropCheck_), b(showCropAction_);
    showCropCheck_->setChecked(on);
    if (showCropAction_) showCropAction_->setChecked(on);
}

bool MainWindow::cropBoxShown() const { return showCropCheck_->isChecked(); }

void MainWindow::setSlabPlane(std::optional<SliceAxis> plane) {
    slabNormal_ = plane ? std::optional<Vec3>(planeFrame(*plane).normal) : std::nullopt;
    {
        const QSignalBlocker block(slabPlaneBox_);
        slabPlaneBox_->setCurrentIndex(plane ? int(*plane) + 1 : 0);
    }
    if (cuts_.slab) refreshCuts();
}

std::optional<SliceAxis> MainWindow::slabPlane() const {
    const int i = slabPlaneBox_->currentIndex();
    return i <= 0 ? std::nullopt : std::optional<SliceAxis>(SliceAxis(i - 1));
}

void MainWindow::crosshairMoved() {
    if (cuts_.slab) refreshCuts(true);
}

void MainWindow::resetCuts() {
    setCutControls(Cuts{});
    if (volume_) requestRender(false);
}

void MainWindow::clipAtSlicePlane(SliceAxis a, bool otherSide) {
    if (!volume_) return;
    if (clips_.size() >= size_t(kMaxClipPlanes)) clips_.erase(clips_.begin());  // the oldest goes
    Vec3 n = planeFrame(a).normal;
    if (otherSide) n = {-n[0], -n[1], -n[2]};
    clips_.push_back({n, n[0] * cursor_[0] + n[1] * cursor_[1] + n[2] * cursor_[2]});
    refreshCuts();
}

void MainWindow::refreshCuts(bool preview) {
    Cuts c;
    if (cropCheck_->isChecked())
        c.crop = CropBox{{cropBoxes_[0]->value(), cropBoxes_[2]->value(), cropBoxes_[4]->value()},
                         {cropBoxes_[1]->value(), cropBoxes_[3]->value(), cropBoxes_[5]->value()}};
    c.clips = clips_;
    if (slabBox_->value() > 0) c.slab = Slab{cursor_, slabBox_->value(), slabNormal_};
    showCuts(c);
    if (!volume_) return;
    if (preview) {
        requestRender(true);
        cutsSettle_->start();
    } else {
        cutsSettle_->stop();
        requestRender(false);
    }
}

void MainWindow::setCutControls(const Cuts& c) {
    const CropBox box = c.crop.value_or(volume_ ? volumeBounds(*volume_) : CropBox{});
    for (auto* b : cropBoxes_) b->blockSignals(true);
    for (int d = 0; d < 3; ++d) {
        cropBoxes_[2 * d]->setValue(box.lo[d]);
        cropBoxes_[2 * d + 1]->setValue(box.hi[d]);
    }
    for (auto* b : cropBoxes_) b->blockSignals(false);
    const QSignalBlocker a(cropCheck_), b(slabBox_);
    cropCheck_->setChecked(c.crop.has_value());
    slabBox_->setValue(c.slab ? c.slab->thickness_mm : 0);
    if (c.slab) {
        // The orientation follows the slab's normal: the view direction, a slice plane's normal, or
        // another normal (kept; the combo then names none).
        slabNormal_ = c.slab->normal;
        int item = slabNormal_ ? -1 : 0;
        for (SliceAxis plane : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal})
            if (slabNormal_ && *slabNormal_ == planeFrame(plane).normal) item = int(plane) + 1;
        const QSignalBlocker block(slabPlaneBox_);
        slabPlaneBox_->setCurrentIndex(item);
    }
    clips_ = c.clips;
    showCuts(c);
}

void MainWindow::showCuts(const Cuts& c) {
    cuts_ = c;
    for (auto* s : slices_) s->setCropBox(c.crop);
    cropHandles_->setBox(CropBox{{cropBoxes_[0]->value(), cropBoxes_[2]->value(), cropBoxes_[4]->value()},
                                 {cropBoxes_[1]->value(), cropBoxes_[3]->value(), cropBoxes_[5]->value()}});
    QStringList parts;
    if (c.crop) parts << tr("crop box");
    if (!c.clips.empty()) parts << tr("%n clip plane(s)", "", int(c.clips.size()));
    if (c.slab)
        parts << (slabPlane() ? tr("slab %1 mm ∥ %2").arg(c.slab->thickness_mm, 0, 'f', 1).arg(toString(*slabPlane()))
                              : tr("slab %1 mm").arg(c.slab->thickness_mm, 0, 'f', 1));
    cutsInfo_->setText(parts.isEmpty() ? tr("No cuts: the whole volume") : parts.join(", "));
}

}  // namespace hdrvr::viewer
