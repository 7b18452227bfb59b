// MainWindow's rendering and display settings: the Rendering dock (operator, display profile and
// factorization, tone map, preview screen, renderer, image size, window/level) and the setters it drives.
#include "app/viewer/main_window.h"

#include "app/renderers.h"
#include "app/viewer/main_window_operators.h"
#include "hdr/display/present.h"
#include "render/cpu/cpu_raycaster.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#include "render/vtk/vtk_renderer.h"
#endif

#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>
#include <QSpinBox>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

namespace {

PiecewiseLinear scaleLevels(PiecewiseLinear f, double s) {
    for (auto& p : f.points) p.y *= s;
    return f;
}

struct WlPreset {
    const char* name;
    double window, level;
};
const WlPreset kWlPresets[] = {{"Soft tissue", 400, 40}, {"Brain", 80, 40},    {"Bone", 2000, 500},
                               {"Lung", 1500, -600},     {"Subdural", 200, 75}};
}  // namespace
void MainWindow::buildRenderingDock() {
    // Rendering and display controls.
    auto* controls = new QWidget;
    auto* form = new QFormLayout(controls);
    operatorBox_ = new QComboBox;
    for (const OperatorInfo& o : kOperators) operatorBox_->addItem(operatorTitle(o.op), QString(o.name));
    form->addRow(tr("Operator"), operatorBox_);
    profileBox_ = new QComboBox;
    profileBox_->setObjectName("profileBox");
    for (const auto& n : library_.names()) profileBox_->addItem(QString::fromStdString(n));
    profileBox_->setCurrentText(QString::fromStdString(profile_->name()));
    form->addRow(tr("Display"), profileBox_);
    factorizationBox_ = new QComboBox;
    factorizationBox_->setObjectName("factorizationBox");
    factorizationBox_->addItem(tr("JND-optimal backlight"), QString(toString(FactorizationMethod::JndOptimal)));
    factorizationBox_->addItem(tr("Seetzen 2004 (local maxima)"), QString(toString(FactorizationMethod::Seetzen)));
    factorizationBox_->setToolTip(tr("Dual-modulation displays: how the backlight drive is chosen. JND-optimal minimises "
                                     "the JND error of the shown image; Seetzen takes local maxima and divides."));
    form->addRow(tr("Factorization"), factorizationBox_);
    displayCheck_ = new QLabel;
    displayCheck_->setObjectName("displayCheck");
    displayCheck_->setWordWrap(true);
    displayCheck_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    displayCheck_->setToolTip(tr("The JND error of what the display would show (forward model) against the rendered "
                                 "luminance; a warning above %1 JND at p99 or %2 % clipped pixels")
                                  .arg(kWarnP99Jnd).arg(100 * kWarnClippedFraction));
    form->addRow(tr("Display check"), displayCheck_);
    budgetValue_ = new QLabel;
    budgetValue_->setWordWrap(true);
    form->addRow(tr("JND budget"), budgetValue_);
    toneMapBox_ = new QComboBox;
    toneMapBox_->addItem(tr("Log-linear (f-stops)"), "log-linear");
    toneMapBox_->addItem(tr("JND range"), "jnd-range");
    form->addRow(tr("Tone map"), toneMapBox_);
    auto* expRow = new QHBoxLayout;
    exposureSlider_ = new QSlider(Qt::Horizontal);
    exposureSlider_->setRange(-32, 32);  // quarter stops, −8 … +8
    exposureSlider_->setPageStep(4);
    exposureLabel_ = new QLabel;
    exposureLabel_->setMinimumWidth(70);
    expRow->addWidget(exposureSlider_, 1);
    expRow->addWidget(exposureLabel_);
    form->addRow(tr("Exposure"), expRow);
    screenBox_ = new QComboBox;
    screenBox_->setObjectName("screenProfileBox");
    for (const auto& n : library_.names()) screenBox_->addItem(QString::fromStdString(n));
    screenBox_->setCurrentText(QString::fromStdString(screenProfile_->name()));
    screenBox_->setToolTip(tr("The display profile of the screen this window is on (the preview tone maps to it)"));
    form->addRow(tr("Preview screen"), screenBox_);
    rendererBox_ = new QComboBox;
    for (const QString& n : rendererNames()) rendererBox_->addItem(n);
    rendererBox_->setToolTip(QString::fromStdString(app::renderers().help()));
    form->addRow(tr("Renderer"), rendererBox_);
    sizeBox_ = new QSpinBox;
    sizeBox_->setRange(64, 2048);
    sizeBox_->setSingleStep(64);
    sizeBox_->setSuffix(" px");
    sizeBox_->setValue(renderSize_);
    sizeBox_->setObjectName("renderSizeBox");
    fitSizeBox_ = new QCheckBox(tr("Follow the view"));
    fitSizeBox_->setObjectName("fitSizeBox");
    fitSizeBox_->setToolTip(tr("Render at the 3D view's own resolution (device pixels); uncheck to fix the size"));
    auto* sizeRow = new QWidget;
    auto* sizeLayout = new QHBoxLayout(sizeRow);
    sizeLayout->setContentsMargins(0, 0, 0, 0);
    sizeLayout->addWidget(sizeBox_);
    sizeLayout->addWidget(fitSizeBox_, 1);
    form->addRow(tr("Image size"), sizeRow);
    shadingBox_ = new QCheckBox(tr("Shading limited to %1 JND").arg(shadingLimit_, 0, 'f', 0));
    shadingBox_->setObjectName("shadingBox");
    form->addRow(QString(), shadingBox_);
    sumMaxBox_ = new QCheckBox(tr("Sums fill the JND budget (brightest pixel at the TF's top)"));
    sumMaxBox_->setChecked(sumFillsBudget_);
    sumMaxBox_->setToolTip(tr("Off: normalized by the reference length, so a ray through it of one material shows that material's level"));
    form->addRow(QString(), sumMaxBox_);
    renderInfo_ = new QLabel;
    renderInfo_->setWordWrap(true);
    renderInfo_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    renderInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow(tr("Render"), renderInfo_);
    volumeInfo_ = new QLabel;
    volumeInfo_->setWordWrap(true);
    volumeInfo_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    form->addRow(tr("Volume"), volumeInfo_);

    // Window/level for the slice views.
    windowBox_ = new QDoubleSpinBox;
    windowBox_->setRange(1, 10000);
    windowBox_->setDecimals(0);
    windowBox_->setSuffix(" HU");
    windowBox_->setValue(400);
    levelBox_ = new QDoubleSpinBox;
    levelBox_->setRange(-2000, 5000);
    levelBox_->setDecimals(0);
    levelBox_->setSuffix(" HU");
    levelBox_->setValue(40);
    wlPresetBox_ = new QComboBox;
    wlPresetBox_->addItem(tr("Preset…"));
    wlPresetBox_->setToolTip(tr("CT window presets in HU (only for HU data)"));
    for (const auto& p : kWlPresets) wlPresetBox_->addItem(tr(p.name));
    auto* wlRow = new QHBoxLayout;
    wlRow->addWidget(new QLabel(tr("W")));
    wlRow->addWidget(windowBox_);
    wlRow->addWidget(new QLabel(tr("L")));
    wlRow->addWidget(levelBox_);
    form->addRow(tr("Slices"), wlRow);
    form->addRow(QString(), wlPresetBox_);

    auto* controlsDock = new QDockWidget(tr("Rendering"), this);
    controlsDock->setObjectName("renderingDock");
    controlsDock->setWidget(controls);
    addDockWidget(Qt::LeftDockWidgetArea, controlsDock);

    connect(operatorBox_, &QComboBox::currentIndexChanged, this, [this](int i) { setOperator(kOperators[size_t(i)].op); });
    connect(profileBox_, &QComboBox::currentTextChanged, this, [this](const QString& n) { setProfile(n); });
    connect(factorizationBox_, &QComboBox::currentIndexChanged, this, [this](int) {
        factorization_ = parseFactorizationMethod(factorizationBox_->currentData().toString().toStdString());
        refreshOutputWindow();
    });
    connect(toneMapBox_, &QComboBox::currentIndexChanged, this,
            [this](int i) { setToneMap(i == 0 ? ToneMap::LogLinear : ToneMap::JndRange); });
    connect(exposureSlider_, &QSlider::valueChanged, this, [this](int v) { setExposure(v / 4.0); });
    connect(screenBox_, &QComboBox::currentTextChanged, this, [this](const QString& n) {
        try {
            screenProfile_ = std::make_shared<const DisplayProfile>(library_.load(n.toStdString()));
            refreshDisplayed();
            refreshGalleryTone();
        } catch (const std::exception& e) {
            showError(QString::fromStdString(e.what()));
        }
    });
    connect(rendererBox_, &QComboBox::currentTextChanged, this, [this](const QString& n) { setRenderer(n); });
    connect(sizeBox_, &QSpinBox::valueChanged, this, [this](int v) { setRenderSize(v); });
    connect(fitSizeBox_, &QCheckBox::toggled, this, [this](bool on) { setRenderSizeFollowsView(on); });
    refreshSizeBox();
    connect(sumMaxBox_, &QCheckBox::toggled, this, [this](bool on) { setSumFillsBudget(on); });
    connect(shadingBox_, &QCheckBox::toggled, this, [this](bool on) {
        shading_ = on;
        previewCost_.clear();  // shading costs per sample: the old previews size the next one wrongly
        requestRender(false);
    });
    auto applyWl = [this] {
        for (auto* s : slices_) s->setWindowLevel({windowBox_->value(), levelBox_->value()});
    };
    connect(windowBox_, &QDoubleSpinBox::valueChanged, this, applyWl);
    connect(levelBox_, &QDoubleSpinBox::valueChanged, this, applyWl);
    connect(wlPresetBox_, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i <= 0) return;
        windowBox_->setValue(kWlPresets[i - 1].window);
        levelBox_->setValue(kWlPresets[i - 1].level);
        wlPresetBox_->setCurrentIndex(0);
    });
    exposureLabel_->setText(tr("%1 stops").arg(exposure_, 0, 'f', 2));
}

void MainWindow::setSumFillsBudget(bool on) {
    sumFillsBudget_ = on;
    if (sumMaxBox_->isChecked() != on) {
        sumMaxBox_->blockSignals(true);
        sumMaxBox_->setChecked(on);
        sumMaxBox_->blockSignals(false);
    }
    if (kindOf(op_) == OperatorKind::Sum) requestRender(false);
}

void MainWindow::setOperator(Operator op) {
    const int i = int(op);  // the combo lists kOperators, which is in the enum's order
    if (operatorBox_->currentIndex() != i) {
        operatorBox_->blockSignals(true);
        operatorBox_->setCurrentIndex(i);
        operatorBox_->blockSignals(false);
    }
    op_ = op;
    if (lookOp_ && *lookOp_ != op) {
        // A preset's reference length and shading belong to its operator's TF: another operator
        // starts from the defaults (a DVR preset's 3 mm would saturate a sum).
        lookOp_.reset();
        referenceMm_ = 0;
        setShading(false, Shading{}.limit_jnd);
        presetName_.clear();
    }
    refreshEditor();
    requestRender(false);
}

void MainWindow::setProfile(const QString& name) {
    std::shared_ptr<const DisplayProfile> p;
    try {
        p = std::make_shared<const DisplayProfile>(library_.load(name.toStdString()));
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return;
    }
    // TFs keep their fraction of the JND budget when the display changes (like presets do).
    const double s = double(p->jndSteps()) / std::max(1, profile_->jndSteps());
    for (auto& [op, tf] : tfs_) tf.level = scaleLevels(tf.level, s);
    budget_ = std::min(budget_ * s, double(p->jndSteps() - 1));
    // The shading limit too: a preset states it as a fraction of the display's JND steps, and the
    // default keeps the share of the budget it had (the label follows).
    setShading(shading_, shadingLimit_ * s);
    history_.transform([&](ViewState& v) {
        v.tf.level = scaleLevels(v.tf.level, s);
        v.budget = std::min(v.budget * s, double(p->jndSteps() - 1));
    });
    profile_ = p;
    if (profileBox_->currentText() != name) {
        profileBox_->blockSignals(true);
        profileBox_->setCurrentText(name);
        profileBox_->blockSignals(false);
    }
    budgetSlider_->blockSignals(true);
    budgetSlider_->setRange(0, p->jndSteps() - 1);
    budgetSlider_->setValue(int(std::lround(budget_)));
    budgetSlider_->blockSignals(false);
    budgetLabel_->setText(tr("%1 JND").arg(budget_, 0, 'f', 0));
    lastFull_.reset();
    refreshBudget();
    refreshEditor();
    refreshGallery();
    if (outputStatus_) refreshOutputStatus();
    requestRender(false);
}

void MainWindow::setToneMap(ToneMap t) {
    toneMap_ = t;
    if (toneMapBox_->currentIndex() != (t == ToneMap::LogLinear ? 0 : 1))
        toneMapBox_->setCurrentIndex(t == ToneMap::LogLinear ? 0 : 1);
    exposureSlider_->setEnabled(t == ToneMap::LogLinear);
    refreshDisplayed();
    refreshGalleryTone();
}

void MainWindow::setExposure(double stops) {
    exposure_ = std::clamp(stops, -8.0, 8.0);
    const int v = int(std::lround(exposure_ * 4));
    if (exposureSlider_->value() != v) exposureSlider_->setValue(v);
    exposureLabel_->setText(tr("%1%2 stops").arg(exposure_ > 0 ? "+" : "").arg(exposure_, 0, 'f', 2));
    refreshDisplayed();
    refreshGalleryTone();
}

QStringList MainWindow::rendererNames() {
    QStringList names;
    for (const std::string& n : app::renderers().availableNames()) names << QString::fromStdString(n);
    return names;
}

void MainWindow::setRenderer(const QString& requested) {
    const RendererEntry* entry = nullptr;
    try {
        entry = &app::renderers().find(requested.toStdString());  // a canonical name or an alias
    } catch (const InputError& e) {
        return showError(QString::fromStdString(e.what()));
    }
    const QString name = QString::fromStdString(entry->name);
    if (name == controller_->rendererName()) return;
    std::unique_ptr<VolumeRenderer> r = entry->make();
    controller_->setRenderer(std::move(r));
    useHostedView(name == kVtkGpuName);
    if (rendererBox_->currentText() != name) {
        rendererBox_->blockSignals(true);
        rendererBox_->setCurrentText(name);
        rendererBox_->blockSignals(false);
    }
    lastFull_.reset();
    previewCost_.clear();
    requestRender(false);
}

void MainWindow::setRenderSize(int px) {
    fitSize_ = false;
    renderSize_ = std::clamp(px, 32, 4096);
    refreshSizeBox();
    requestRender(false);
}

void MainWindow::setRenderSizeFollowsView(bool on) {
    fitSize_ = on;
    if (on) renderSize_ = fittedRenderSize(*view_);
    refreshSizeBox();
    requestRender(false);
}

int MainWindow::fittedRenderSize(const QWidget& view) {
    const double side = std::min(view.width(), view.height()) * view.devicePixelRatioF();
    return std::clamp(int(std::ceil(side / 16.0)) * 16, 64, 2048);
}

void MainWindow::refreshSizeBox() {
    const QSignalBlocker a(sizeBox_), b(fitSizeBox_);
    sizeBox_->setValue(renderSize_);
    sizeBox_->setEnabled(!fitSize_);
    fitSizeBox_->setChecked(fitSize_);
}

}  // namespace hdrvr::viewer
