// MainWindow's transfer function: the editor dock and its buttons, the per-operator TFs and the
// automatic ones (linear ramp, JND histogram equalization, focus+context).
#include "app/viewer/main_window.h"

#include "app/resources.h"
#include "app/viewer/tf_editor.h"
#include "render/auto_tf.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QStatusBar>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

namespace hdrvr::viewer {

namespace {
// The user's preset folder (created on first use), or the built-in one when there is no home.
QString presetFolderForDialogs() {
    const auto folders = app::presetFolders();
    std::error_code ec;
    std::filesystem::create_directories(folders.front().path, ec);
    return QString::fromStdString((ec ? folders.back().path : folders.front().path).string());
}
}  // namespace

void MainWindow::buildTfDock() {
    // Transfer-function editor and its buttons.
    auto* tfPanel = new QWidget;
    auto* tfLayout = new QVBoxLayout(tfPanel);
    editor_ = new TfEditor;
    tfLayout->addWidget(editor_, 1);
    auto* buttons = new QHBoxLayout;
    channelBox_ = new QComboBox;
    channelBox_->addItem(tr("Level (JND)"));
    channelBox_->addItem(tr("Chroma a*"));
    channelBox_->addItem(tr("Chroma b*"));
    auto* ramp = new QPushButton(tr("Linear ramp"));
    auto* equalize = new QPushButton(tr("Equalize histogram"));
    equalize->setObjectName("equalizeButton");
    equalize->setToolTip(tr("JND-space histogram equalization: data space for the sum operators and DVR, "
                            "image space (projected maxima) for the max operators"));
    fcBox_ = new QCheckBox(tr("Focus+context"));
    budgetSlider_ = new QSlider(Qt::Horizontal);
    budgetSlider_->setRange(0, profile_->jndSteps() - 1);
    budgetSlider_->setValue(int(budget_));
    budgetSlider_->setMinimumWidth(140);
    budgetLabel_ = new QLabel;
    budgetLabel_->setMinimumWidth(90);
    auto* loadP = new QPushButton(tr("Load preset…"));
    auto* saveP = new QPushButton(tr("Save preset…"));
    auto* clearChroma = new QPushButton(tr("No chroma"));
    buttons->addWidget(channelBox_);
    buttons->addWidget(clearChroma);
    buttons->addWidget(ramp);
    buttons->addWidget(equalize);
    buttons->addSpacing(12);
    buttons->addWidget(fcBox_);
    buttons->addWidget(new QLabel(tr("context budget")));
    buttons->addWidget(budgetSlider_);
    buttons->addWidget(budgetLabel_);
    buttons->addStretch(1);
    buttons->addWidget(loadP);
    buttons->addWidget(saveP);
    tfLayout->addLayout(buttons);
    // The focus by value: dragged on the histogram; the Otsu suggestion in one click.
    auto* focusRow = new QHBoxLayout;
    focusRangeLabel_ = new QLabel;
    focusRangeLabel_->setObjectName("focusRangeLabel");
    otsuButton_ = new QPushButton(tr("Use Otsu"));
    otsuButton_->setObjectName("useOtsuButton");
    otsuButton_->setToolTip(tr("Focus on the dense class above the second Otsu threshold of the value histogram "
                               "(the marker on the histogram): bone and contrast for CT"));
    wholeTfButton_ = new QPushButton(tr("Focus where the TF is non-zero"));
    wholeTfButton_->setObjectName("wholeTfFocusButton");
    wholeTfButton_->setToolTip(tr("No focus range: the focus is wherever the transfer function is above zero (the paper's choice)"));
    focusRow->addWidget(focusRangeLabel_);
    focusRow->addWidget(otsuButton_);
    focusRow->addWidget(wholeTfButton_);
    focusRow->addStretch(1);
    tfLayout->addLayout(focusRow);
    auto* tfDock = new QDockWidget(tr("Transfer function"), this);
    tfDock->setObjectName("tfDock");
    tfDock->setWidget(tfPanel);
    addDockWidget(Qt::BottomDockWidgetArea, tfDock);

    connect(channelBox_, &QComboBox::currentIndexChanged, this, [this](int i) {
        editor_->setChannel(static_cast<TfEditor::Channel>(i));
        if (i != 0) tfChanged(false);  // a new chroma channel starts neutral: render with it
    });
    connect(clearChroma, &QPushButton::clicked, this, [this] {
        TransferFunction tf = userTf();
        tf.a_star.reset();
        tf.b_star.reset();
        channelBox_->setCurrentIndex(0);
        setUserTf(tf);
    });
    connect(editor_, &TfEditor::edited, this, [this](bool dragging) { tfChanged(dragging); });
    connect(editor_, &TfEditor::focusRangeEdited, this, [this](bool dragging) {
        focusRange_ = editor_->focusRange();
        refreshFocusRangeLabel();
        requestRender(dragging);
    });
    connect(otsuButton_, &QPushButton::clicked, this, &MainWindow::useOtsuFocus);
    connect(wholeTfButton_, &QPushButton::clicked, this, [this] { setFocusRange(std::nullopt); });
    connect(ramp, &QPushButton::clicked, this, &MainWindow::applyLinearRamp);
    connect(equalize, &QPushButton::clicked, this, &MainWindow::applyHistogramEqualization);
    connect(fcBox_, &QCheckBox::toggled, this, &MainWindow::setFocusContext);
    connect(budgetSlider_, &QSlider::valueChanged, this, [this](int v) { setContextBudget(v); });
    connect(budgetSlider_, &QSlider::sliderReleased, this, [this] { requestRender(false); });
    connect(loadP, &QPushButton::clicked, this, [this] {
        // The dialog opens in the user's preset folder (where Save preset… puts them), not the last
        // DICOM folder; the Presets menu lists the built-in ones.
        const QString f = QFileDialog::getOpenFileName(this, tr("Load TF preset"), presetFolderForDialogs(), tr("Presets (*.json)"));
        if (!f.isEmpty()) loadPreset(f);
    });
    connect(saveP, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save TF preset"), presetFolderForDialogs() + "/preset.json",
                                                       tr("Presets (*.json)"));
        if (!f.isEmpty()) savePresetTo(f);
    });
    budgetLabel_->setText(tr("%1 JND").arg(budget_, 0, 'f', 0));
    refreshFocusRangeLabel();
}

std::optional<ValueRange> MainWindow::otsuFocus() const {
    if (!fields_) return std::nullopt;
    if (!otsuFocus_) otsuFocus_ = otsuFocusRange(*fields_);
    return *otsuFocus_;
}

void MainWindow::setFocusRange(std::optional<ValueRange> range) {
    focusRange_ = range;
    refreshFocusRangeLabel();
    refreshEditor();
    requestRender(false);
}

void MainWindow::useOtsuFocus() {
    if (const auto r = otsuFocus()) setFocusRange(r);
    else statusBar()->showMessage(tr("No Otsu suggestion: the value histogram has no two classes above the background"), 5000);
}

void MainWindow::refreshFocusRangeLabel() {
    if (!focusRangeLabel_) return;
    const QString unit = volume_ && volume_->values_hu ? QStringLiteral(" HU") : QString();
    focusRangeLabel_->setText(focusRange_ ? tr("Focus %1 … %2%3").arg(focusRange_->lo, 0, 'f', 0).arg(focusRange_->hi, 0, 'f', 0).arg(unit)
                                          : tr("Focus: where the TF is non-zero (drag on the histogram for a range)"));
}

TransferFunction MainWindow::defaultTf(Operator op) const {
    const Operand o = operandOf(op);
    const Field& f = fields_->field(o);
    const double top = profile_->jndSteps();
    // DVR: a ramp over the upper 70 % of the value range (bone and contrast for CT); the sums and
    // maxima: the paper's baseline ramp over the whole operand range. A middle point gives a handle.
    const double lo = op == Operator::Dvr ? f.min + 0.3 * (f.max - f.min) : f.min;
    const double hi = f.max > lo ? f.max : lo + 1;
    TransferFunction tf = linearRamp(o, lo, hi, top);
    if (tf.level.points.size() == 2)
        tf.level.points.insert(tf.level.points.begin() + 1, {0.5 * (lo + hi), 0.5 * top});
    return tf;
}

const TransferFunction& MainWindow::userTf() const {
    static const TransferFunction empty;
    const auto it = tfs_.find(op_);
    return it == tfs_.end() ? empty : it->second;
}

void MainWindow::setUserTf(const TransferFunction& tf) {
    tfs_[op_] = tf;
    presetName_.clear();
    editor_->setTransferFunction(tf);
    requestRender(false);
}

void MainWindow::refreshEditor() {
    if (!fields_) return;
    if (!tfs_.count(op_)) tfs_[op_] = defaultTf(op_);
    editor_->setDisplay(profile_);
    editor_->setHistogram(fields_->histogram(operandOf(op_), 256));
    editor_->setTransferFunction(tfs_[op_]);
    editor_->setChannel(static_cast<TfEditor::Channel>(channelBox_->currentIndex()));
    const bool fcAllowed = kindOf(op_) != OperatorKind::Max && operandOf(op_) == Operand::Value;
    const bool fcOn = fcAllowed && focusContext_;
    fcBox_->setEnabled(fcAllowed);
    budgetSlider_->setEnabled(fcOn);
    editor_->setContextBudget(fcOn ? std::optional<double>(budget_) : std::nullopt);
    editor_->setFocusRange(focusRange_);
    editor_->setOtsuFocus(fcOn ? otsuFocus() : std::nullopt);
    for (QWidget* w : {static_cast<QWidget*>(otsuButton_), static_cast<QWidget*>(wholeTfButton_),
                       static_cast<QWidget*>(focusRangeLabel_)})
        w->setEnabled(fcOn);
    // The horizontal axis in the operand's unit: HU (HU/mm for the gradient) where the study is in HU.
    const bool hu = volume_ && volume_->values_hu;
    switch (operandOf(op_)) {
    case Operand::Value: editor_->setOperandUnit(tr("value"), hu ? "HU" : ""); break;
    case Operand::Gradient: editor_->setOperandUnit(tr("gradient"), hu ? "HU/mm" : ""); break;
    case Operand::Product: editor_->setOperandUnit(tr("value × gradient"), hu ? QString::fromUtf8("HU²/mm") : ""); break;
    }
}

void MainWindow::tfChanged(bool dragging) {
    tfs_[op_] = editor_->transferFunction();
    presetName_.clear();
    requestRender(dragging);
}

void MainWindow::applyLinearRamp() {
    if (!fields_) return;
    TransferFunction tf = linearRamp(*fields_, operandOf(op_), *profile_);
    const TransferFunction& old = userTf();
    tf.a_star = old.a_star;
    tf.b_star = old.b_star;
    setUserTf(tf);
}

void MainWindow::applyHistogramEqualization() {
    if (!fields_) return;
    const TransferFunction& old = userTf();
    TransferFunction tf;
    if (kindOf(op_) == OperatorKind::Max) {
        // Image space: the histogram of the projected maxima of the current view (auto_tf.h).
        if (!lastFull_ || lastFull_->op != op_ || lastFull_->profile != profile_) {
            pendingImageEqualize_ = true;
            requestRender(false);
            return;
        }
        tf = jndHistogramEqualizeProjected(lastFull_->result, operandOf(op_), *profile_);
    } else if (kindOf(op_) == OperatorKind::Dvr && operandOf(op_) == Operand::Value) {
        // DVR: equalizing every voxel (air and soft tissue included) would make the head a white
        // block; the DVR automatic TF veils the soft class and equalizes the dense one (auto_tf.h).
        tf = dvrAutoTf(*fields_, *profile_).tf;
    } else {
        tf = jndHistogramEqualize(*fields_, operandOf(op_), *profile_);
    }
    pendingImageEqualize_ = false;
    // The exact equalization has a point per histogram bin (~250), too many to edit: the editor gets
    // the closest curve of at most kEditableTfPoints points (auto_tf.h), and its error is stated.
    const SimplifiedCurve editable = simplifyCurve(tf.level, kEditableTfPoints);
    lastEqualize_ = EqualizeSummary{tf.level.points.size(), editable.curve.points.size(), editable.max_jnd, editable.mean_jnd};
    tf.level = editable.curve;
    tf.a_star = old.a_star;
    tf.b_star = old.b_star;
    setUserTf(tf);
    statusBar()->showMessage(tr("Equalized: %1 control points, within %2 JND (mean %3 JND) of the exact equalization's %4")
                                 .arg(lastEqualize_->points)
                                 .arg(lastEqualize_->maxJnd, 0, 'f', 1)
                                 .arg(lastEqualize_->meanJnd, 0, 'f', 1)
                                 .arg(lastEqualize_->exactPoints));
}

void MainWindow::setFocusContext(bool on) {
    focusContext_ = on;
    if (fcBox_->isChecked() != on) {
        fcBox_->blockSignals(true);
        fcBox_->setChecked(on);
        fcBox_->blockSignals(false);
    }
    refreshEditor();
    requestRender(false);
}

void MainWindow::setContextBudget(double jnd) {
    budget_ = std::clamp(jnd, 0.0, double(profile_->jndSteps() - 1));
    budgetLabel_->setText(tr("%1 JND").arg(budget_, 0, 'f', 0));
    if (budgetSlider_->value() != int(std::lround(budget_))) {
        budgetSlider_->blockSignals(true);
        budgetSlider_->setValue(int(std::lround(budget_)));
        budgetSlider_->blockSignals(false);
    }
    refreshEditor();
    requestRender(budgetSlider_->isSliderDown());
}

}  // namespace hdrvr::viewer
