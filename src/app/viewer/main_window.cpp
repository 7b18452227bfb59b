// MainWindow: construction, buildUi (the window as a table of contents), the menus and toolbar,
// the saved settings, the title and the JND budget line. The parts live beside it by concern:
// main_window_views.cpp (3D and slice views, rendering), main_window_settings.cpp (the Rendering
// dock), main_window_tf.cpp (transfer function), main_window_measurements.cpp, main_window_files.cpp
// (open, presets, save and export) and main_window_output.cpp (output windows, display check).
#include "app/viewer/main_window.h"

#include "app/renderers.h"
#include "app/resources.h"
#include "app/viewer/calibration_window.h"
#include "app/viewer/main_window_operators.h"
#include "app/viewer/output_window.h"
#include "app/viewer/preset_io.h"
#include "app/viewer/render_view.h"
#include "core/error.h"
#include "core/output_set.h"
#include "render/cpu/cpu_raycaster.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#include "render/vtk/vtk_renderer.h"
#endif

#include <QAction>
#include <QActionGroup>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDragEnterEvent>
#include <QDialog>
#include <QDropEvent>
#include <QFile>
#include <QFileDialog>
#include <QGuiApplication>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTextBrowser>
#include <QVBoxLayout>
#include <QStatusBar>
#include <QToolBar>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace hdrvr::viewer {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), library_(app::displayFolders()),
      controller_(std::make_unique<RenderController>(app::renderers().make(kCpuRaycasterName))) {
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
    connect(&outputWatcher_, &QFutureWatcher<void>::finished, this, [this] {
        if (processingPending_) startDisplayProcessing();
    });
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

// The window as a table of contents: each part builds its widgets and connects them.
void MainWindow::buildUi() {
    buildViews();             // the 3D view beside the three slice views (main_window_views.cpp)
    buildRenderingDock();     // operator, display, tone map, renderer, window/level (main_window_settings.cpp)
    buildMeasurementsDock();  // the slice views' measurements (main_window_measurements.cpp)
    buildTfDock();            // the transfer-function editor and its buttons (main_window_tf.cpp)
    buildCutsDock();          // crop box, clip planes, slab (main_window_cuts.cpp)
    buildStatusBar();         // budget, progress, cancel and the output line
}

// Status bar: the display's budget always visible, progress and cancel.
void MainWindow::buildStatusBar() {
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
    connect(cancelButton_, &QPushButton::clicked, this, [this] {
        controller_->cancel();
        progress_->setVisible(false);
        view_->setProgress(-1);
        cancelButton_->setEnabled(false);
        statusBar()->showMessage(tr("Render cancelled"), 3000);
    });
}

void MainWindow::showManual() {
    const std::filesystem::path file = app::manualFile();
    QFile in(QString::fromStdString(file.string()));
    if (!in.open(QIODevice::ReadOnly)) {
        QMessageBox::warning(this, tr("Manual"),
                             tr("The manual is not installed: %1 cannot be read (%2).")
                                 .arg(QString::fromStdString(file.string()), in.errorString()));
        return;
    }
    auto* dialog = findChild<QDialog*>("manualWindow");
    if (!dialog) {
        dialog = new QDialog(this);
        dialog->setObjectName("manualWindow");
        dialog->setWindowTitle(tr("hdrvr manual"));
        auto* browser = new QTextBrowser(dialog);
        browser->setObjectName("manualBrowser");
        browser->setOpenExternalLinks(false);
        auto* layout = new QVBoxLayout(dialog);
        layout->setContentsMargins(0, 0, 0, 0);
        layout->addWidget(browser);
        dialog->resize(900, 800);
    }
    auto* browser = dialog->findChild<QTextBrowser*>("manualBrowser");
    // Relative image paths (docs/…) resolve against the README's own folder.
    browser->setSearchPaths({QString::fromStdString(file.parent_path().string())});
    browser->setMarkdown(QString::fromUtf8(in.readAll()));
    dialog->show();
    dialog->raise();
}

void MainWindow::buildMenus() {
    auto* file = menuBar()->addMenu(tr("&File"));
    auto* open = file->addAction(tr("&Open folder or DICOMDIR…"), this, [this] { showImport(); });
    open->setShortcut(QKeySequence::Open);
    file->addAction(tr("Open built-in &phantom"), this, &MainWindow::openDefaultVolume);
    auto* openSceneAction = file->addAction(tr("Open &scene…"), this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, tr("Open scene"), {}, tr("hdrvr scenes (*.hdrvr.json);;JSON (*.json)"));
        if (!f.isEmpty() && !openScene(f)) QMessageBox::warning(this, tr("Scene not opened"), lastError_);
    });
    openSceneAction->setObjectName("openSceneAction");
    openSceneAction->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O));
    auto* saveSceneAction = file->addAction(tr("Save s&cene…"), this, [this] {
        QString f = QFileDialog::getSaveFileName(this, tr("Save scene"), "scene.hdrvr.json", tr("hdrvr scenes (*.hdrvr.json)"));
        if (f.isEmpty()) return;
        if (!f.endsWith(".json")) f += ".hdrvr.json";
        if (!saveSceneTo(f)) QMessageBox::warning(this, tr("Scene not saved"), lastError_);
    });
    saveSceneAction->setObjectName("saveSceneAction");
    saveSceneAction->setShortcut(QKeySequence::Save);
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
    png->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_P));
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
    file->addAction(tr("&Query/Retrieve…"), this, [this] { showQueryRetrieve(); })->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
    file->addAction(tr("Send to PA&CS…"), this, [this] { showSendToPacs(); });
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

    auto* edit = menuBar()->addMenu(tr("&Edit"));
    undoAction_ = edit->addAction(tr("&Undo"), this, [this] { undoView(); });
    undoAction_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Z));
    redoAction_ = edit->addAction(tr("&Redo"), this, [this] { redoView(); });
    redoAction_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
    for (QAction* a : {undoAction_, redoAction_}) {
        a->setToolTip(tr("The operator, transfer function, focus+context, cuts and camera"));
        a->setEnabled(false);
    }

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
    showCropAction_ = view->addAction(tr("Show &crop box"), this, [this](bool on) { setCropBoxShown(on); });
    showCropAction_->setCheckable(true);
    showCropAction_->setShortcut(QKeySequence(Qt::Key_B));
    showCropAction_->setToolTip(tr("The crop box in the 3D view, a handle on each face: drag one to move that face"));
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
    for (int i = 0; i < int(kOperators.size()); ++i) {
        const Operator op = kOperators[size_t(i)].op;
        render->addAction(operatorTitle(op), this, [this, op] { setOperator(op); })
            ->setShortcut(QKeySequence(Qt::CTRL | (Qt::Key_1 + i)));
    }
    render->addSeparator();
    render->addAction(tr("Linear ramp"), this, &MainWindow::applyLinearRamp)->setShortcut(QKeySequence(Qt::Key_L));
    render->addAction(tr("Equalize histogram"), this, &MainWindow::applyHistogramEqualization)
        ->setShortcut(QKeySequence(Qt::Key_H));
    render->addAction(tr("Toggle focus+context"), this, [this] { fcBox_->toggle(); })->setShortcut(QKeySequence(Qt::Key_F));
    render->addAction(tr("Cancel render"), this, [this] { cancelButton_->click(); })->setShortcut(QKeySequence(Qt::Key_Escape));

    // One click to a preset: the user's own (~/.config/hdrvr/presets) and the built-in ones, listed
    // anew each time the menu opens so that a preset saved meanwhile is there (`hdrvr presets list`).
    auto* presets = menuBar()->addMenu(tr("&Presets"));
    presets->setObjectName("presetsMenu");
    // Owned by the window, so the menu's clear() keeps it for the toolbar.
    auto* gallery = new QAction(tr("&Gallery…"), this);
    gallery->setObjectName("presetGalleryAction");
    gallery->setShortcut(QKeySequence(Qt::Key_G));
    gallery->setToolTip(tr("Every preset as a thumbnail rendered on the open study; a click applies it"));
    connect(gallery, &QAction::triggered, this, [this] { openPresetGallery(); });
    connect(presets, &QMenu::aboutToShow, this, [this, presets, gallery] {
        presets->clear();
        presets->addAction(gallery);
        presets->addSeparator();
        std::vector<std::string> problems;
        std::string source;
        for (const PresetEntry& e : listPresets(app::presetFolders(), &problems)) {
            if (e.source != source) presets->addSection(e.source == "user" ? tr("Your presets") : tr("Built-in presets"));
            source = e.source;
            QAction* a = presets->addAction(tr("%1  (%2)").arg(QString::fromStdString(e.preset.name), operatorTitle(e.preset.op)));
            a->setToolTip(QString::fromStdString(e.preset.description));
            a->setStatusTip(QString::fromStdString(e.preset.description));
            const QString presetFile = QString::fromStdString(e.file.string());
            connect(a, &QAction::triggered, this, [this, presetFile] { loadPreset(presetFile); });
        }
        presets->setToolTipsVisible(true);
        for (const auto& p : problems) presets->addAction(tr("Left out: %1").arg(QString::fromStdString(p)))->setEnabled(false);
    });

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
    help->addAction(tr("&Manual"), this, [this] { showManual(); });
    // Every shortcut, read from the menus' own actions, so the list cannot drift from what the keys do.
    help->addAction(tr("&Keyboard shortcuts"), this, [this] {
        QString rows;
        for (QAction* top : menuBar()->actions()) {
            if (!top->menu()) continue;
            for (QAction* a : top->menu()->actions()) {
                const QList<QAction*> inner = a->menu() ? a->menu()->actions() : QList<QAction*>{a};
                for (QAction* b : inner)
                    if (!b->shortcut().isEmpty())
                        rows += QStringLiteral("<tr><td><b>%1</b></td><td>&nbsp;&nbsp;%2 › %3</td></tr>")
                                    .arg(b->shortcut().toString(QKeySequence::NativeText).toHtmlEscaped(),
                                         top->text().remove('&').toHtmlEscaped(), b->text().remove('&').toHtmlEscaped());
            }
        }
        QMessageBox box(QMessageBox::NoIcon, tr("Keyboard shortcuts"), QStringLiteral("<table>%1</table>").arg(rows),
                        QMessageBox::Close, this);
        box.setObjectName("shortcutsBox");
        box.exec();
    })->setShortcut(QKeySequence(Qt::Key_F1));
    help->addAction(tr("&About hdrvr"), this, [this] {
        QMessageBox::about(this, tr("About hdrvr"),
                           tr("<b>hdrvr-viewer %1</b> (built %2)<br>Volume rendering for high-dynamic-range displays "
                              "with transfer functions in JND space (DICOM PS3.14).<br><br><b>Intended use.</b> Viewing "
                              "CT volume renderings and reformatted slices on calibrated displays, beside the original "
                              "images. It is not a certified medical device: a finding is made on the original "
                              "DICOM images at a diagnostic workstation, never on a rendering alone.<br><br>"
                              "Built with %3; running on Qt %4.")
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
    tb->addAction(gallery);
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
        op_ = kOperators[size_t(opIndex)].op;
        operatorBox_->blockSignals(true);
        operatorBox_->setCurrentIndex(opIndex);
        operatorBox_->blockSignals(false);
    }
    toneMapBox_->setCurrentIndex(s.value("view/toneMap").toString() == "jnd-range" ? 1 : 0);
    exposureSlider_->setValue(int(std::lround(s.value("view/exposure", 0.0).toDouble() * 4)));
    if (s.value("render/followView", true).toBool()) setRenderSizeFollowsView(true);
    else setRenderSize(s.value("render/size", renderSize_).toInt());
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
    s.setValue("render/followView", fitSize_);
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

void MainWindow::setWrappedText(QLabel* label, const QString& text) {
    label->setText(text);
    label->setMinimumHeight(label->heightForWidth(std::max(label->width(), 200)));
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

void MainWindow::showError(const QString& message) {
    lastError_ = message;
    statusBar()->showMessage(message, 10000);
}

}  // namespace hdrvr::viewer
