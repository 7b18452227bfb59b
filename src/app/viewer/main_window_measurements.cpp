// MainWindow's measurements: the linked-MPR crosshair, the slice tools and the measurements dock.
#include "app/viewer/main_window.h"

#include <QAction>
#include <QActionGroup>
#include <QDockWidget>
#include <QListWidget>
#include <QPushButton>
#include <QVBoxLayout>

namespace hdrvr::viewer {

void MainWindow::buildMeasurementsDock() {
    // The slice views' measurements, all planes, in the order they were made.
    auto* measurePanel = new QWidget;
    auto* measureLayout = new QVBoxLayout(measurePanel);
    measurementsList_ = new QListWidget;
    measurementsList_->setObjectName("measurementsList");
    measurementsList_->setWordWrap(true);  // an ROI's line is longer than the dock is wide
    measureLayout->addWidget(measurementsList_);
    auto* clearMeasurements = new QPushButton(tr("Clear measurements"));
    clearMeasurements->setObjectName("clearMeasurements");
    measureLayout->addWidget(clearMeasurements);
    connect(clearMeasurements, &QPushButton::clicked, this, [this] {
        for (auto* s : slices_) s->clearMeasurements();
    });
    auto* measureDock = new QDockWidget(tr("Measurements"), this);
    measureDock->setObjectName("measurementsDock");
    measureDock->setWidget(measurePanel);
    addDockWidget(Qt::LeftDockWidgetArea, measureDock);
}

void MainWindow::setCrosshairPoint(const Vec3& p) {
    if (!volume_) return;
    cursor_ = p;
    // Each view's plane moves to the slice nearest the point; the point then lies on all three shown
    // planes (snapped along each normal to its slice), and every view draws the other two through it.
    for (auto* s : slices_) {
        s->blockSignals(true);
        s->setSlice(sliceIndexAt(*volume_, s->axis(), cursor_));
        s->blockSignals(false);
        cursor_ = slicePoint(*volume_, s->axis(), s->slice(), cursor_);
    }
    for (auto* s : slices_) s->setCrosshair(cursor_);
    crosshairMoved();
}

void MainWindow::setSliceTool(SliceTool t) {
    for (auto* s : slices_) s->setTool(t);
    if (!toolGroup_) return;
    const char* name = t == SliceTool::Navigate ? "toolNavigate" : t == SliceTool::Distance ? "toolDistance" : "toolEllipse";
    for (auto* a : toolGroup_->actions())
        if (a->objectName() == name && !a->isChecked()) a->setChecked(true);
}

QStringList MainWindow::measurementLines() const {
    QStringList out;
    for (auto* s : slices_)
        for (const auto& m : s->measurements()) out << m.text(s->valueUnit());
    return out;
}

void MainWindow::refreshMeasurements() {
    if (!measurementsList_) return;
    measurementsList_->clear();
    measurementsList_->addItems(measurementLines());
}

}  // namespace hdrvr::viewer
