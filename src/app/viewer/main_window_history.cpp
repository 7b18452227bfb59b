// MainWindow: undo/redo of the reader's choices for the 3D view (view_history.h): the operator, its
// TF, focus+context and its budget, the cuts and the camera.
#include "app/viewer/main_window.h"

#include "app/viewer/render_view.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>

#include <cmath>

namespace hdrvr::viewer {

ViewState MainWindow::currentViewState() const {
    ViewState s;
    s.op = op_;
    if (const auto it = tfs_.find(op_); it != tfs_.end()) s.tf = it->second;
    s.focusContext = focusContext_;
    s.budget = budget_;
    s.focusRange = focusRange_;
    s.cuts = cuts_;
    s.camera = viewCamera();
    s.camera.width = s.camera.height = 0;  // the image size is not the reader's view of the volume
    return s;
}

void MainWindow::recordViewState() {
    if (restoringView_ || !fields_) return;
    history_.record(currentViewState());
    refreshUndoActions();
}

void MainWindow::refreshUndoActions() {
    if (undoAction_) undoAction_->setEnabled(history_.canUndo());
    if (redoAction_) redoAction_->setEnabled(history_.canRedo());
}

void MainWindow::undoView() {
    if (const auto s = history_.undo()) applyViewState(*s);
    refreshUndoActions();
}

void MainWindow::redoView() {
    if (const auto s = history_.redo()) applyViewState(*s);
    refreshUndoActions();
}

void MainWindow::applyViewState(const ViewState& s) {
    restoringView_ = true;
    op_ = s.op;
    tfs_[s.op] = s.tf;
    focusContext_ = s.focusContext;
    budget_ = s.budget;
    focusRange_ = s.focusRange;
    refreshFocusRangeLabel();
    {
        const QSignalBlocker a(operatorBox_), b(fcBox_), c(budgetSlider_);
        operatorBox_->setCurrentIndex(int(s.op));  // the combo lists kOperators in the enum's order
        fcBox_->setChecked(s.focusContext);
        budgetSlider_->setValue(int(std::lround(s.budget)));
    }
    budgetLabel_->setText(tr("%1 JND").arg(budget_, 0, 'f', 0));
    refreshEditor();
    setCutControls(s.cuts);
    setViewCamera(s.camera);
    restoringView_ = false;
}

void MainWindow::setViewCamera(Camera c) {
#ifdef HDRVR_VIEWER_VTK
    if (hostedViewActive()) {
        c.width = glView_->camera().width;
        c.height = glView_->camera().height;
        glView_->setCamera(c);
    }
#endif
    c.width = view_->camera().width;
    c.height = view_->camera().height;
    view_->setCamera(c);  // emits cameraChanged: the one render request
}

}  // namespace hdrvr::viewer
