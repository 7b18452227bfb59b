#include "app/viewer/main_window.h"

#include "app/resources.h"
#include "app/viewer/calibration_window.h"
#include "app/viewer/import_dialog.h"
#include "app/viewer/output_window.h"
#include "app/viewer/preset_io.h"
#include "app/viewer/render_view.h"
#include "app/viewer/tf_editor.h"

#include "hdr/display/display_processor.h"
#include "hdr/error.h"
#include "hdr/image_io.h"
#include "hdr/output_set.h"
#include "hdr/present.h"
#include "hdr/present_io.h"
#include "hdr/tone_map.h"
#include "render/auto_tf.h"
#include "render/cpu_raycaster.h"
#include "render/preset_json.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#include "render/vtk/vtk_renderer.h"
#endif

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QBuffer>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QActionGroup>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStackedWidget>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <filesystem>
#include <tuple>
#include <cmath>
#include <optional>

namespace hdrvr::viewer {

namespace {
const Operator kOperators[] = {Operator::Dvr,      Operator::SumValue, Operator::SumGradient, Operator::SumProduct,
                               Operator::MaxValue, Operator::MaxGradient, Operator::MaxProduct};

QString operatorTitle(Operator op) {
    switch (op) {
    case Operator::Dvr: return QObject::tr("DVR (emission–absorption)");
    case Operator::SumValue: return QObject::tr("Sum of value");
    case Operator::SumGradient: return QObject::tr("Sum of gradient");
    case Operator::SumProduct: return QObject::tr("Sum of value × gradient");
    case Operator::MaxValue: return QObject::tr("Max of value (MIP)");
    case Operator::MaxGradient: return QObject::tr("Max of gradient");
    case Operator::MaxProduct: return QObject::tr("Max of value × gradient");
    }
    return {};
}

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

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), library_(app::displayFolders()),
      controller_(std::make_unique<RenderController>(std::make_unique<CpuRaycaster>())) {
    setObjectName("hdrvrMainWindow");
    // Display profiles: the HDR target (default the projector-backlit display of the paper) and the
    // ordinary screen this window runs on (the preview tone maps to it).
    const auto names = library_.names();
    if (names.empty()) throw InputError("viewer: no display profiles found in the resource folders");
    auto pick = [&](const std::string& want) {
        return std::find(names.begin(), names.end(), want) != names.end() ? want : names.front();
    };
    profile_ = std::make_shared<const DisplayProfile>(library_.load(pick("hdr-projector-2700")));
    screenProfile_ = std::make_shared<const DisplayProfile>(library_.load(pick("lcd-desktop-300")));

    connect(controller_.get(), &RenderController::finished, this, &MainWindow::onRendered);
    connect(controller_.get(), &RenderController::progress, this, [this](quint64 id, double f) {
        if (id != controller_->latestId()) return;
        progress_->setVisible(true);
        progress_->setValue(int(f * 1000));
        cancelButton_->setEnabled(true);
        view_->setProgress(f);
    });
    connect(controller_.get(), &RenderController::failed, this, [this](quint64, QString msg) {
        progress_->setVisible(false);
        view_->setProgress(-1);
        showError(msg);
        emit renderFailed(msg);
    });
    connect(controller_.get(), &RenderController::cancelled, this, [this](quint64 id) {
        if (id >= controller_->latestId() && !controller_->busy()) {
            progress_->setVisible(false);
            view_->setProgress(-1);
        }
    });
    buildUi();
    buildMenus();
    restoreSettings();
    setAcceptDrops(true);
    refreshBudget();
    refreshTitle();
}

MainWindow::~MainWindow() {
    controller_->cancel();
    controller_->waitForDone();
    outputWatcher_.waitForFinished();
    fieldsWatcher_.waitForFinished();
    delete output_;
    delete backlight_;
}

void MainWindow::buildUi() {
    // Central: the 3D view beside the three slice views.
    auto* central = new QSplitter(Qt::Horizontal);
    view_ = new RenderView;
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

    // Rendering and display controls.
    auto* controls = new QWidget;
    auto* form = new QFormLayout(controls);
    operatorBox_ = new QComboBox;
    for (Operator op : kOperators) operatorBox_->addItem(operatorTitle(op), QString(toString(op)));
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
    rendererBox_->setToolTip(tr("cpu-raycaster: the CPU reference; vtk-gpu: the VTK GPU path (same integral)"));
    form->addRow(tr("Renderer"), rendererBox_);
    sizeBox_ = new QSpinBox;
    sizeBox_->setRange(64, 2048);
    sizeBox_->setSingleStep(64);
    sizeBox_->setSuffix(" px");
    sizeBox_->setValue(renderSize_);
    form->addRow(tr("Image size"), sizeBox_);
    shadingBox_ = new QCheckBox(tr("Shading limited to 30 JND"));
    form->addRow(QString(), shadingBox_);
    renderInfo_ = new QLabel;
    renderInfo_->setWordWrap(true);
    renderInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow(tr("Render"), renderInfo_);
    volumeInfo_ = new QLabel;
    volumeInfo_->setWordWrap(true);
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

    auto* tfDock = new QDockWidget(tr("Transfer function"), this);
    tfDock->setObjectName("tfDock");
    tfDock->setWidget(tfPanel);
    addDockWidget(Qt::BottomDockWidgetArea, tfDock);

    // Status bar: the display's budget always visible, progress and cancel.
    budgetStatus_ = new QLabel;
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setMaximumWidth(220);
    progress_->setVisible(false);
    cancelButton_ = new QPushButton(tr("Cancel"));
    cancelButton_->setObjectName("cancelRenderButton");
    cancelButton_->setEnabled(false);
    statusBar()->addPermanentWidget(progress_);
    statusBar()->addPermanentWidget(cancelButton_);
    statusBar()->addPermanentWidget(budgetStatus_);
    outputStatus_ = new QLabel;
    outputStatus_->setObjectName("outputStatus");
    statusBar()->addPermanentWidget(outputStatus_);
    refreshOutputStatus();

    connect(operatorBox_, &QComboBox::currentIndexChanged, this, [this](int i) { setOperator(kOperators[i]); });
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
        } catch (const std::exception& e) {
            showError(QString::fromStdString(e.what()));
        }
    });
    connect(rendererBox_, &QComboBox::currentTextChanged, this, [this](const QString& n) { setRenderer(n); });
    connect(sizeBox_, &QSpinBox::valueChanged, this, [this](int v) { setRenderSize(v); });
    connect(shadingBox_, &QCheckBox::toggled, this, [this](bool on) {
        shading_ = on;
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
    connect(ramp, &QPushButton::clicked, this, &MainWindow::applyLinearRamp);
    connect(equalize, &QPushButton::clicked, this, &MainWindow::applyHistogramEqualization);
    connect(fcBox_, &QCheckBox::toggled, this, &MainWindow::setFocusContext);
    connect(budgetSlider_, &QSlider::valueChanged, this, [this](int v) { setContextBudget(v); });
    connect(budgetSlider_, &QSlider::sliderReleased, this, [this] { requestRender(false); });
    connect(loadP, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, tr("Load TF preset"), {}, tr("Presets (*.json)"));
        if (!f.isEmpty()) loadPreset(f);
    });
    connect(saveP, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save TF preset"), "preset.json", tr("Presets (*.json)"));
        if (!f.isEmpty()) savePresetTo(f);
    });
    connect(cancelButton_, &QPushButton::clicked, this, [this] {
        controller_->cancel();
        progress_->setVisible(false);
        view_->setProgress(-1);
        cancelButton_->setEnabled(false);
        statusBar()->showMessage(tr("Render cancelled"), 3000);
    });
    budgetLabel_->setText(tr("%1 JND").arg(budget_, 0, 'f', 0));
    exposureLabel_->setText(tr("%1 stops").arg(exposure_, 0, 'f', 2));
}

void MainWindow::buildMenus() {
    auto* file = menuBar()->addMenu(tr("&File"));
    auto* open = file->addAction(tr("&Open folder or DICOMDIR…"), this, [this] { showImport(); });
    open->setShortcut(QKeySequence::Open);
    file->addAction(tr("Open built-in &phantom"), this, &MainWindow::openDefaultVolume);
    file->addSeparator();
    auto* exr = file->addAction(tr("Save luminance &EXR…"), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save luminance"), "luminance.exr", "EXR (*.exr)");
        if (!f.isEmpty()) saveLuminanceExr(f);
    });
    exr->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    auto* png = file->addAction(tr("Save preview &PNG…"), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save preview"), "preview.png", "PNG (*.png)");
        if (!f.isEmpty()) savePreviewPng(f);
    });
    png->setShortcut(QKeySequence::Save);
    auto* present = file->addAction(tr("Save display &outputs…"), this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Folder for the display outputs"));
        if (d.isEmpty()) return;
        // The command line's rule: a folder with other files is written into only when asked to.
        bool overwrite = false;
        if (!OutputSet::usableWithoutOverwrite(d.toStdString(), "present")) {
            if (QMessageBox::question(this, tr("Folder holds other files"),
                                      tr("%1 holds files that are not earlier display outputs. Write into it anyway? "
                                         "Files of the same names are replaced; the others stay.")
                                          .arg(d)) != QMessageBox::Yes)
                return;
            overwrite = true;
        }
        savePresentOutputs(d, overwrite);
    });
    present->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

    auto* view = menuBar()->addMenu(tr("&View"));
    view->addAction(tr("&Reset camera"), this, [this] {
#ifdef HDRVR_VIEWER_VTK
        if (hostedViewActive()) return glView_->resetCamera();
#endif
        view_->resetCamera();
    })->setShortcut(QKeySequence(Qt::Key_Home));
    auto* out = view->addAction(tr("&Output window on screen…"), this, [this] {
        openOutputWindow(QGuiApplication::screens().size() > 1 ? 1 : 0);
    });
    out->setShortcut(QKeySequence(Qt::Key_F11));
    // Where the output screen has fewer bits than the profile (depth 24 for a 10-bit display).
    auto* ditherMenu = view->addMenu(tr("Output &dither where bits are lost"));
    auto* ditherGroup = new QActionGroup(ditherMenu);
    for (auto d : {ScreenDither::Ordered, ScreenDither::OrderedTemporal, ScreenDither::Nearest}) {
        QAction* a = ditherMenu->addAction(d == ScreenDither::Ordered           ? tr("8×8 ordered dither")
                                           : d == ScreenDither::OrderedTemporal ? tr("8×8 ordered dither, moving each frame")
                                                                                : tr("Nearest level (no dither)"));
        a->setCheckable(true);
        a->setChecked(d == outputDither_);
        ditherGroup->addAction(a);
        connect(a, &QAction::triggered, this, [this, d] {
            outputDither_ = d;
            if (output_) output_->setDither(d);
            refreshOutputStatus();
        });
    }
    view->addAction(tr("&Backlight window on screen…"), this, [this] { openBacklightWindow(QGuiApplication::screens().size() > 2 ? 2 : 0); })
        ->setShortcut(QKeySequence(Qt::SHIFT | Qt::Key_F11));
    view->addAction(tr("Exposure +1 stop"), this, [this] { setExposure(exposure_ + 1); })->setShortcut(QKeySequence(Qt::Key_BracketRight));
    view->addAction(tr("Exposure −1 stop"), this, [this] { setExposure(exposure_ - 1); })->setShortcut(QKeySequence(Qt::Key_BracketLeft));
    view->addAction(tr("Toggle tone map"), this, [this] {
        setToneMap(toneMap_ == ToneMap::LogLinear ? ToneMap::JndRange : ToneMap::LogLinear);
    })->setShortcut(QKeySequence(Qt::Key_T));
    view->addSeparator();
    neuroAction_ = view->addAction(tr("Neurological slice convention (patient's right on the right)"));
    neuroAction_->setCheckable(true);
    neuroAction_->setToolTip(tr("Off: radiological (axial seen from the feet, the patient's right on the viewer's left)"));
    connect(neuroAction_, &QAction::toggled, this, [this](bool on) {
        setSliceConvention(on ? SliceConvention::Neurological : SliceConvention::Radiological);
    });
    phiAction_ = view->addAction(tr("Show patient identity in the title"));
    phiAction_->setCheckable(true);
    connect(phiAction_, &QAction::toggled, this, &MainWindow::setShowPatientIdentity);

    auto* render = menuBar()->addMenu(tr("&Render"));
    for (int i = 0; i < 7; ++i) {
        const Operator op = kOperators[i];
        render->addAction(operatorTitle(op), this, [this, op] { setOperator(op); })
            ->setShortcut(QKeySequence(Qt::CTRL | (Qt::Key_1 + i)));
    }
    render->addSeparator();
    render->addAction(tr("Linear ramp"), this, &MainWindow::applyLinearRamp)->setShortcut(QKeySequence(Qt::Key_L));
    render->addAction(tr("Equalize histogram"), this, &MainWindow::applyHistogramEqualization)
        ->setShortcut(QKeySequence(Qt::Key_H));
    render->addAction(tr("Toggle focus+context"), this, [this] { fcBox_->toggle(); })->setShortcut(QKeySequence(Qt::Key_F));
    render->addAction(tr("Cancel render"), this, [this] { cancelButton_->click(); })->setShortcut(QKeySequence(Qt::Key_Escape));

    // The slice views' left-button tool: the crosshair, or a measurement.
    auto* measure = menuBar()->addMenu(tr("&Measure"));
    toolGroup_ = new QActionGroup(this);
    const std::tuple<SliceTool, QString, const char*, Qt::Key> toolList[] = {
        {SliceTool::Navigate, tr("&Crosshair (move the linked planes)"), "toolNavigate", Qt::Key_C},
        {SliceTool::Distance, tr("&Distance"), "toolDistance", Qt::Key_D},
        {SliceTool::Ellipse, tr("&Ellipse ROI"), "toolEllipse", Qt::Key_E}};
    QList<QAction*> toolActions;
    for (const auto& [tool, title, name, key] : toolList) {
        auto* a = measure->addAction(title);
        a->setObjectName(name);
        a->setCheckable(true);
        a->setChecked(tool == SliceTool::Navigate);
        a->setShortcut(QKeySequence(key));
        toolGroup_->addAction(a);
        toolActions << a;
        connect(a, &QAction::triggered, this, [this, t = tool] { setSliceTool(t); });
    }
    measure->addSeparator();
    measure->addAction(tr("Clear &measurements"), this, [this] {
        for (auto* s : slices_) s->clearMeasurements();
    });

    auto* tools = menuBar()->addMenu(tr("&Tools"));
    tools->addAction(tr("&Calibrate display…"), this, [this] { openCalibration(); })
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_K));

    auto* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&About hdrvr"), this, [this] {
        QMessageBox::about(this, tr("About hdrvr"),
                           tr("<b>hdrvr-viewer %1</b> (built %2)<br>Volume rendering for high-dynamic-range displays "
                              "with transfer functions in JND space (DICOM PS3.14).<br><br>Built with %3; running on Qt %4.")
                               .arg(QStringLiteral(HDRVR_VERSION), QStringLiteral(HDRVR_BUILD_DATE),
                                    QStringLiteral(HDRVR_BUILT_WITH), QString::fromLatin1(qVersion())));
    });

    auto* tb = addToolBar(tr("Main"));
    tb->setObjectName("mainToolBar");
    tb->addAction(open);
    tb->addAction(exr);
    tb->addAction(png);
    tb->addAction(present);
    tb->addAction(out);
    tb->addSeparator();
    tb->addActions(toolActions);
    tb->addSeparator();
    auto* budget = new QLabel;
    budget->setObjectName("toolbarBudget");
    budget->setContentsMargins(8, 0, 8, 0);
    tb->addWidget(budget);
    connect(this, &MainWindow::volumeOpened, budget, [budget, this] { budget->setText(budgetText()); });
    connect(profileBox_, &QComboBox::currentTextChanged, budget, [budget, this] { budget->setText(budgetText()); });
    budget->setText(budgetText());
}

void MainWindow::restoreSettings() {
    QSettings s;
    restoreGeometry(s.value("window/geometry").toByteArray());
    restoreState(s.value("window/state").toByteArray());
    const QString profile = s.value("display/profile").toString();
    if (!profile.isEmpty() && profileBox_->findText(profile) >= 0) profileBox_->setCurrentText(profile);
    const int fz = factorizationBox_->findData(s.value("display/factorization").toString());
    if (fz >= 0) factorizationBox_->setCurrentIndex(fz);
    const QString screen = s.value("display/screen").toString();
    if (!screen.isEmpty() && screenBox_->findText(screen) >= 0) screenBox_->setCurrentText(screen);
    const QString op = s.value("render/operator").toString();
    const int opIndex = operatorBox_->findData(op);
    if (opIndex >= 0) {
        op_ = kOperators[opIndex];
        operatorBox_->blockSignals(true);
        operatorBox_->setCurrentIndex(opIndex);
        operatorBox_->blockSignals(false);
    }
    toneMapBox_->setCurrentIndex(s.value("view/toneMap").toString() == "jnd-range" ? 1 : 0);
    exposureSlider_->setValue(int(std::lround(s.value("view/exposure", 0.0).toDouble() * 4)));
    sizeBox_->setValue(s.value("render/size", renderSize_).toInt());
    const QString renderer = s.value("render/renderer").toString();
    if (rendererNames().contains(renderer)) setRenderer(renderer);
    phiAction_->setChecked(s.value("privacy/showPatientIdentity", false).toBool());
}

void MainWindow::closeEvent(QCloseEvent* e) {
    QSettings s;
    s.setValue("window/geometry", saveGeometry());
    s.setValue("window/state", saveState());
    s.setValue("display/profile", QString::fromStdString(profile_->name()));
    s.setValue("display/factorization", factorizationBox_->currentData().toString());
    s.setValue("display/screen", QString::fromStdString(screenProfile_->name()));
    s.setValue("render/operator", QString(toString(op_)));
    s.setValue("view/toneMap", QString(toString(toneMap_)));
    s.setValue("view/exposure", exposure_);
    s.setValue("render/size", renderSize_);
    s.setValue("render/renderer", controller_->rendererName());
    s.setValue("privacy/showPatientIdentity", showPhi_);
    controller_->cancel();
    if (output_) output_->close();
    if (backlight_) backlight_->close();
    if (calibration_) calibration_->close();
    QMainWindow::closeEvent(e);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls() && !e->mimeData()->urls().isEmpty() && e->mimeData()->urls().front().isLocalFile())
        e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
    const auto urls = e->mimeData()->urls();
    if (!urls.isEmpty()) showImport(urls.front().toLocalFile());
}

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

void MainWindow::setSliceConvention(SliceConvention c) {
    for (auto* s : slices_) s->setConvention(c);
    if (neuroAction_ && neuroAction_->isChecked() != (c == SliceConvention::Neurological))
        neuroAction_->setChecked(c == SliceConvention::Neurological);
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
        patientName_ = series->patientName;
        patientId_ = series->patientId;
        seriesLabel_ = series->label;
        tfs_.clear();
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
    volumeInfo_->setText(info);
    refreshTitle();
    refreshEditor();
    emit volumeOpened();
    requestRender(false);
    // The gradient and product fields (the other operators' operands) are computed in the background,
    // so switching the operator later does not compute them on the GUI thread.
    fieldsWatcher_.waitForFinished();
    fieldsWatcher_.setFuture(QtConcurrent::run([f = fields_] {
        f->field(Operand::Gradient);
        f->field(Operand::Product);
    }));
}

void MainWindow::refreshTitle() {
    QString t = "hdrvr-viewer";
    if (volume_) {
        QString what = QString::fromStdString(volume_->description.empty() ? seriesLabel_ : volume_->description);
        if (!volume_->modality.empty()) what += " [" + QString::fromStdString(volume_->modality) + "]";
        t += " — " + what;
        // Patient identity only when the user has asked for it (privacy by default).
        if (showPhi_ && (!patientName_.empty() || !patientId_.empty()))
            t += " — " + QString::fromStdString(patientName_) + " (" + QString::fromStdString(patientId_) + ")";
    }
    setWindowTitle(t);
}

void MainWindow::setShowPatientIdentity(bool on) {
    showPhi_ = on;
    if (phiAction_ && phiAction_->isChecked() != on) phiAction_->setChecked(on);
    refreshTitle();
}

QString MainWindow::budgetText() const {
    const auto& p = *profile_;
    return tr("%1 · %2 · %3–%4 cd/m² · %5 JND")
        .arg(QString::fromStdString(p.name()), toString(p.kind()))
        .arg(p.minLuminance().cd_m2, 0, 'g', 3)
        .arg(p.maxLuminance().cd_m2, 0, 'f', 0)
        .arg(p.jndSteps());
}

void MainWindow::refreshBudget() {
    budgetStatus_->setText(budgetText());
    const auto& p = *profile_;
    budgetValue_->setText(tr("<b>%1 JND</b> (GSDF index %2 … %3)")
                              .arg(p.jndSteps())
                              .arg(p.jndMin().value, 0, 'f', 1)
                              .arg(p.jndMax().value, 0, 'f', 1));
}

SliceView* MainWindow::sliceView(SliceAxis a) const { return slices_[static_cast<int>(a)]; }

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
    fcBox_->setEnabled(fcAllowed);
    budgetSlider_->setEnabled(fcAllowed && focusContext_);
    editor_->setContextBudget(fcAllowed && focusContext_ ? std::optional<double>(budget_) : std::nullopt);
}

void MainWindow::tfChanged(bool dragging) {
    tfs_[op_] = editor_->transferFunction();
    requestRender(dragging);
}

void MainWindow::setOperator(Operator op) {
    const int i = int(std::find(std::begin(kOperators), std::end(kOperators), op) - std::begin(kOperators));
    if (operatorBox_->currentIndex() != i) {
        operatorBox_->blockSignals(true);
        operatorBox_->setCurrentIndex(i);
        operatorBox_->blockSignals(false);
    }
    op_ = op;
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
    if (outputStatus_) refreshOutputStatus();
    requestRender(false);
}

void MainWindow::setToneMap(ToneMap t) {
    toneMap_ = t;
    if (toneMapBox_->currentIndex() != (t == ToneMap::LogLinear ? 0 : 1))
        toneMapBox_->setCurrentIndex(t == ToneMap::LogLinear ? 0 : 1);
    exposureSlider_->setEnabled(t == ToneMap::LogLinear);
    refreshDisplayed();
}

void MainWindow::setExposure(double stops) {
    exposure_ = std::clamp(stops, -8.0, 8.0);
    const int v = int(std::lround(exposure_ * 4));
    if (exposureSlider_->value() != v) exposureSlider_->setValue(v);
    exposureLabel_->setText(tr("%1%2 stops").arg(exposure_ > 0 ? "+" : "").arg(exposure_, 0, 'f', 2));
    refreshDisplayed();
}

QStringList MainWindow::rendererNames() {
    QStringList names{"cpu-raycaster"};
#ifdef HDRVR_VIEWER_VTK
    names << "vtk-gpu";
#endif
    return names;
}

void MainWindow::setRenderer(const QString& name) {
    if (name == controller_->rendererName()) return;
    std::unique_ptr<VolumeRenderer> r;
    if (name == "cpu-raycaster") r = std::make_unique<CpuRaycaster>();
#ifdef HDRVR_VIEWER_VTK
    else if (name == "vtk-gpu") r = makeVtkRenderer();
#endif
    if (!r) return showError(tr("renderer '%1' is not in this build (%2)").arg(name, rendererNames().join(", ")));
    controller_->setRenderer(std::move(r));
    useHostedView(name == "vtk-gpu");
    if (rendererBox_->currentText() != name) {
        rendererBox_->blockSignals(true);
        rendererBox_->setCurrentText(name);
        rendererBox_->blockSignals(false);
    }
    lastFull_.reset();
    requestRender(false);
}

void MainWindow::setRenderSize(int px) {
    renderSize_ = std::clamp(px, 32, 4096);
    if (sizeBox_->value() != renderSize_) sizeBox_->setValue(renderSize_);
    requestRender(false);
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
    } else {
        tf = jndHistogramEqualize(*fields_, operandOf(op_), *profile_);
    }
    pendingImageEqualize_ = false;
    tf.a_star = old.a_star;
    tf.b_star = old.b_star;
    setUserTf(tf);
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

void MainWindow::loadPreset(const QString& file) {
    try {
        const Preset p = hdrvr::loadPreset(file.toStdString());
        op_ = p.op;
        const int i = int(std::find(std::begin(kOperators), std::end(kOperators), p.op) - std::begin(kOperators));
        operatorBox_->blockSignals(true);
        operatorBox_->setCurrentIndex(i);
        operatorBox_->blockSignals(false);
        tfs_[op_] = p.forDisplay(*profile_);
        if (p.context_budget_fraction) {
            budget_ = *p.context_budget_fraction * profile_->jndSteps();
            focusContext_ = true;
        } else {
            focusContext_ = false;
        }
        fcBox_->blockSignals(true);
        fcBox_->setChecked(focusContext_);
        fcBox_->blockSignals(false);
        setContextBudget(budget_);
        refreshEditor();
        requestRender(false);
        statusBar()->showMessage(tr("Preset '%1' loaded").arg(QString::fromStdString(p.name)), 5000);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
}

void MainWindow::savePresetTo(const QString& file) {
    try {
        const bool fc = focusContext_ && fcBox_->isEnabled();
        const Preset p = makePreset(QFileInfo(file).completeBaseName().toStdString(), op_, userTf(), *profile_,
                                    fc ? std::optional<double>(budget_) : std::nullopt);
        savePreset(p, file.toStdString());
        statusBar()->showMessage(tr("Preset saved to %1").arg(file), 5000);
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
    }
}

void MainWindow::requestRender(bool preview) {
    if (!fields_) return;
    if (!tfs_.count(op_)) tfs_[op_] = defaultTf(op_);
    RenderJob job;
    job.fields = fields_;
    job.profile = profile_;
    job.op = op_;
    job.tf = tfs_[op_];
    job.preview = preview;
    if (focusContext_ && kindOf(op_) != OperatorKind::Max && operandOf(op_) == Operand::Value) {
        FocusContextOptions fc;
        fc.budget_jnd = budget_;
        job.focusContext = fc;
    }
    bool hosted = false;
#ifdef HDRVR_VIEWER_VTK
    hosted = hostedViewActive();
    job.camera = hosted ? glView_->camera() : view_->camera();
#else
    job.camera = view_->camera();
#endif
    // Level of detail: a third of the size and a 4× coarser step while interacting. The hosted view
    // shows the worker's full-quality frame itself, so that one is rendered at the view's own size
    // (and is what is saved and presented).
    const int size = preview ? std::max(32, renderSize_ / 3) : renderSize_;
    if (!hosted || preview) job.camera.width = job.camera.height = size;
    job.settings = renderSettings(preview);
    controller_->submit(std::move(job));
    cancelButton_->setEnabled(true);
}

void MainWindow::onRendered(std::shared_ptr<const RenderOutput> out) {
    last_ = out;
    if (!out->preview) lastFull_ = out;
    progress_->setVisible(false);
    cancelButton_->setEnabled(controller_->busy());
    view_->setProgress(-1);
    lastError_.clear();
    const auto& r = out->result;
    renderInfo_->setText(tr("%1 %2 %3×%4 px, %5 s%6%7")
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
    RenderSettings s;
    s.step_voxels = preview ? 2.0 : 0.5;
    s.shading.enabled = shading_;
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
        if (!last_->preview && last_->error.empty() && last_->renderer == "vtk-gpu")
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

OutputWindow* MainWindow::openOutputWindow(int screenIndex) {
    if (!output_) output_ = new OutputWindow(OutputWindow::Content::Display);
    output_->setDither(outputDither_);
    output_->showOn(outputScreen(screenIndex));
    refreshOutputWindow();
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
    refreshOutputWindow();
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

void MainWindow::refreshOutputWindow() {
    factorizationBox_->setEnabled(displayProcessor(*profile_).factorizes());
    if (!lastFull_) {
        displayCheck_->clear();
        return;
    }
    // The display processing (dual-modulation factorization, PQ) runs off the GUI thread, after every
    // full render: the display check beside the output settings, and the output windows when shown.
    auto out = lastFull_;
    auto profile = out->profile;
    const FactorizationMethod method = factorization_;
    QPointer<OutputWindow> win(output_), bl(backlight_);
    QPointer<MainWindow> self(this);
    outputWatcher_.waitForFinished();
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
    displayCheck_->setText(text);
    displayCheck_->setStyleSheet(f.warnings.empty() ? QString() : QStringLiteral("color: #b35900;"));
    // A dock shares its height with the others and squeezes a wrapped label below its text (the
    // warnings were cut off at both ends): the label claims the height its text needs.
    displayCheck_->setMinimumHeight(displayCheck_->heightForWidth(std::max(displayCheck_->width(), 200)));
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

void MainWindow::showError(const QString& message) {
    lastError_ = message;
    statusBar()->showMessage(message, 10000);
}

}  // namespace hdrvr::viewer
