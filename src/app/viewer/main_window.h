#pragma once
// hdrvr-viewer's main window: the 3D view, three orthogonal slice views, the TF editor and the
// rendering / display controls, the import dialog, the output window and the savers. Rendering runs
// on RenderController's worker; the window only tone-maps and paints what comes back.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "app/viewer/display_image.h"
#include "app/viewer/render_controller.h"
#include "app/viewer/slice_view.h"
#include "app/viewer/view_history.h"
#include "app/viewer/volume_import.h"
#include "hdr/io/profile_json.h"
#include "render/io/preset_json.h"
#include "render/io/scene_json.h"
#include <map>
#include <memory>
#include <optional>
#endif


#include <QFutureWatcher>
#include <QMainWindow>


class QComboBox;
class QLabel;
class QSlider;
class QCheckBox;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QDoubleSpinBox;
class QAction;
class QTimer;
class QStackedWidget;
class QListWidget;
class QSplitter;
class QActionGroup;
class QDockWidget;

namespace hdrvr::viewer {

class RenderView;
class VtkGlView;
class TfEditor;
class CropBoxHandles;
class ImportDialog;
class QueryRetrieveDialog;
class SendDialog;
class OutputWindow;
class CalibrationWindow;
class PresetGallery;

// What undo/redo restores: the reader's choices for the 3D view (not the display, which is the
// room's, nor the image size). The camera's width and height are 0.
struct ViewState {
    Operator op = Operator::Dvr;
    TransferFunction tf;
    bool focusContext = false;
    double budget = 0;
    std::optional<ValueRange> focusRange;
    Camera camera;
    Cuts cuts;
    bool operator==(const ViewState&) const = default;
};

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Data
    void openVolume(std::shared_ptr<const LoadedSeries> series);
    void openDefaultVolume();
    ImportDialog* showImport(const QString& path = {});
    // File → Query/Retrieve…: a retrieved series opens in the series browser.
    QueryRetrieveDialog* showQueryRetrieve();
    // File → Send to PACS…: the rendering as shown, as a Secondary Capture of the open DICOM study;
    // nullptr (with the reason in the status bar) when nothing is rendered or the volume has no study.
    SendDialog* showSendToPacs();
    // A new study started loading: the slices and the 3D view are marked stale at once.
    void markLoading(const QString& what);
    // The slice views' convention (default radiological; render/mpr.h).
    void setSliceConvention(SliceConvention c);
    const Volume* volume() const { return volume_.get(); }

    // Rendering and display choices (the same slots the widgets drive).
    void setOperator(Operator op);
    Operator currentOperator() const { return op_; }
    void setProfile(const QString& name);
    const DisplayProfile& profile() const { return *profile_; }
    const DisplayProfile& screenProfile() const { return *screenProfile_; }
    void setToneMap(ToneMap t);
    void setExposure(double stops);
    double exposure() const { return exposure_; }
    // Renderers this build offers (app/renderers.h): "cpu-raycaster", and "vtk-gpu" when built with
    // src/render/vtk. setRenderer() takes those names or their aliases ("cpu", "gpu").
    static QStringList rendererNames();
    void setRenderer(const QString& name);
    QString rendererName() const { return controller_->rendererName(); }
    // Full-quality image size (square). Setting it fixes it; by default it follows the 3D view (its
    // shorter side in device pixels, so a HiDPI screen gets its own resolution).
    void setRenderSize(int pixels);
    int renderSize() const { return renderSize_; }
    void setRenderSizeFollowsView(bool on);
    bool renderSizeFollowsView() const { return fitSize_; }
    // The side of the next preview of the current operator: as large as renders within
    // kPreviewBudgetS at the cost per pixel its last preview took, at most a third of the full size.
    int previewSize() const;
    static constexpr double kPreviewBudgetS = 0.08;

    // Undo/redo (Ctrl+Z / Ctrl+Shift+Z) of the operator, TF, focus+context and camera: each full
    // render request records the view if it changed.
    void undoView();
    void redoView();
    bool canUndoView() const { return history_.canUndo(); }
    bool canRedoView() const { return history_.canRedo(); }

    // Transfer function
    const TransferFunction& userTf() const;
    void setUserTf(const TransferFunction& tf);
    void applyLinearRamp();
    // Data space for sum, image space for max (both the paper's), the DVR automatic TF for DVR
    // (auto_tf.h dvrAutoTf); simplified to at most kEditableTfPoints points, its error stated.
    void applyHistogramEqualization();
    void setFocusContext(bool on);
    void setContextBudget(double jnd);
    bool focusContext() const { return focusContext_; }
    // The focus chosen by value (auto_tf.h FocusContextOptions::focus_range; HU for CT in HU), dragged
    // on the TF editor's histogram or taken from the Otsu suggestion; nullopt: the paper's choice (the
    // focus is where the TF is non-zero). A new study or a preset starts without one.
    void setFocusRange(std::optional<ValueRange> range);
    std::optional<ValueRange> focusRange() const { return focusRange_; }
    void useOtsuFocus();  // the focus range from otsuFocusRange (none when the study has no classes)
    std::optional<ValueRange> otsuFocus() const;
    double contextBudget() const { return budget_; }
    void loadPreset(const QString& file);
    void savePresetTo(const QString& file);
    // A preset's operator, TF, focus+context, reference length and shading, then a render.
    void applyPreset(const Preset& preset);
    // Presets → Gallery… (and the toolbar): the gallery dock, its thumbnails rendered on the open
    // study (preset_gallery.h); a click applies the preset as the menu does. Null until first opened.
    PresetGallery* openPresetGallery();
    PresetGallery* presetGallery() const { return gallery_; }
    // The render of `preset`'s look on the open study, as applyPreset would render it (its operator,
    // TF on this display, focus+context, reference length, shading, slab on the crosshair; the
    // reader's camera and cuts), at `pixels` square, at a 1-voxel step.
    RenderJob presetJob(const Preset& preset, int pixels) const;
    // The preset the TF came from ("" once edited away from it or for the built-in default TF).
    QString presetName() const { return presetName_; }
    double referenceMm() const { return referenceMm_; }  // DVR/sum reference length, 0 = default
    double shadingLimitJnd() const { return shadingLimit_; }
    // The sum operators' normalization: on (the default), the brightest pixel at the TF's top level
    // (SumNormalization::ImageMax, `render --sum-normalize-max`), so a sum fills the display's JND
    // budget; off, the reference length's (a ray through D_ref mm of a material shows its level).
    void setSumFillsBudget(bool on);
    bool sumFillsBudget() const { return sumFillsBudget_; }
    // The last "Equalize histogram": the exact curve's point count and the editable curve's error.
    struct EqualizeSummary {
        size_t exactPoints = 0, points = 0;
        double maxJnd = 0, meanJnd = 0;
    };
    std::optional<EqualizeSummary> lastEqualize() const { return lastEqualize_; }

    // Scenes (render/io/scene_json.h): File → Save scene… (Ctrl+S) writes what decides the 3D image —
    // the study's path and UIDs, operator, TF, focus+context, camera, render size, cuts, display, tone
    // map — so that `hdrvr render --scene` renders the same luminance image. File → Open scene…
    // (Ctrl+Shift+O) loads the study unless it is open and applies the rest. Both report an error in a
    // dialog naming the file (lastError()) and return false.
    Scene currentScene() const;
    bool saveSceneTo(const QString& file);
    bool openScene(const QString& file);
    const SceneStudy& study() const { return study_; }

    // Output
    OutputWindow* openOutputWindow(int screenIndex = -1);
    // Dual modulation: the backlight drive values full-screen on another screen (the projector).
    OutputWindow* openBacklightWindow(int screenIndex = -1);
    OutputWindow* backlightWindow() const { return backlight_; }
    // Tools → Calibrate display…: the calibration session window (calibration_window.h); a profile it
    // saves joins the display lists.
    CalibrationWindow* openCalibration();
    // Help → Manual: the README (resources.h manualFile) in a browser window, its images beside it.
    // A missing file is named in a warning instead.
    void showManual();
    CalibrationWindow* calibrationWindow() const { return calibration_; }
    void saveLuminanceExr(const QString& file);
    void savePreviewPng(const QString& file);
    // The display outputs as one output set (hdr/output_set.h); `overwrite` writes into a folder that
    // holds other files. Returns report.json's text, empty on an error (lastError()).
    QString savePresentOutputs(const QString& dir, bool overwrite = false);
    // The status bar's output line: the profile being driven, the screen it goes to (name, geometry,
    // depth) and how many of its bits reach that screen.
    QString outputStatus() const;
    QLabel* outputStatusLabel() const { return outputStatus_; }

    // For tests and the benchmark
    void requestRender(bool preview);
    std::shared_ptr<const RenderOutput> lastOutput() const { return last_; }
    std::shared_ptr<const DerivedFields> fields() const { return fields_; }
    RenderSettings renderSettings(bool preview) const;  // what a full (or preview) render uses
    // The job a render request submits (without its lead pass); `hosted`: whether the hosted GPU view
    // shows it.
    RenderJob renderJob(bool preview, bool* hosted = nullptr) const;
    const QImage& displayedImage() const { return displayed_; }
    RenderView* renderView() const { return view_; }
    // The VTK GPU path hosted in a QOpenGLWidget: the 3D view while the vtk-gpu renderer is selected
    // (null before it first is, and in builds without VTK). The float result (lastOutput) still
    // comes from the render controller.
    VtkGlView* hostedView() const { return glView_; }
    // The banner with the open study's import warnings (hidden when there are none).
    QLabel* warningsBanner() const { return warningsBanner_; }
    bool hostedViewActive() const;
    TfEditor* tfEditor() const { return editor_; }
    SliceView* sliceView(SliceAxis a) const;
    // Linked MPR: the patient point (LPS, mm) all three slice views pass through and draw the other
    // planes' reference lines at; moving it moves the other views' planes.
    void setCrosshairPoint(const Vec3& p);
    Vec3 crosshairPoint() const { return cursor_; }
    // Cuts (the Cuts dock, render/cuts.h): every render takes cuts(). clipAtSlicePlane adds a clip
    // plane at view a's plane through the crosshair keeping the side its normal points to (or the
    // other side); the oldest goes beyond kMaxClipPlanes. resetCuts: no cuts, the crop box at the
    // volume's bounds.
    const Cuts& cuts() const { return cuts_; }
    void clipAtSlicePlane(SliceAxis a, bool otherSide = false);
    void resetCuts();
    // The crop box drawn in the 3D view with a handle on each face (View → Show crop box, B; the Cuts
    // dock's checkbox): dragging a handle moves that face (and turns the crop on), the spin boxes
    // follow. Every crop change (a handle dragged, a spin box stepped) renders a preview; the full
    // frame follows once the value has been still for RenderView::settleMs or the handle is released.
    void setCropBoxShown(bool on);
    bool cropBoxShown() const;
    CropBoxHandles* cropHandles() const { return cropHandles_; }
    // The slab's orientation: perpendicular to the viewing direction (nullopt, it follows the camera)
    // or parallel to a slice view's plane (its normal, render/cuts.h Slab::normal); centred on the
    // crosshair either way, so moving the crosshair moves the slab.
    void setSlabPlane(std::optional<SliceAxis> plane);
    std::optional<SliceAxis> slabPlane() const;
    // The slice views' left-button tool (View toolbar and Measure menu).
    void setSliceTool(SliceTool t);
    // The measurements panel's lines, one per measurement, as saved with the preview PNG.
    QStringList measurementLines() const;
    QListWidget* measurementsList() const { return measurementsList_; }
    OutputWindow* outputWindow() const { return output_; }
    QString budgetText() const;
    QString lastError() const { return lastError_; }
    bool rendering() const { return controller_->busy(); }
    quint64 latestRenderId() const { return controller_->latestId(); }
    RenderController* controller() const { return controller_.get(); }
    void setShowPatientIdentity(bool on);

signals:
    void imageUpdated(bool preview);
    void renderFailed(QString message);
    void volumeOpened();

protected:
    void closeEvent(QCloseEvent*) override;
    void dragEnterEvent(QDragEnterEvent*) override;
    void dropEvent(QDropEvent*) override;

private:
    // Sets a word-wrapped label of a dock and has it claim the height its text needs: a dock shares its
    // height with the others and squeezes a wrapped label below its text (cut off at both ends).
    static void setWrappedText(QLabel* label, const QString& text);
    void restoreAfterFailedLoad();  // a load failed or was cancelled: the open study is shown again
    void buildUi();  // the parts below, in order
    void buildViews();
    void buildRenderingDock();
    void buildMeasurementsDock();
    void buildTfDock();
    void buildCutsDock();
    // cuts_ from the Cuts dock; re-renders (preview: a preview now, the full frame once the cuts have
    // been still for RenderView::settleMs).
    void refreshCuts(bool preview = false);
    void crosshairMoved();  // the slab follows the crosshair
    void setCutControls(const Cuts& c);  // the Cuts dock and cuts_ from `c`, without a render
    void showCuts(const Cuts& c);        // cuts_, the slice views' crop box and the summary line
    void buildStatusBar();
    void buildMenus();
    void restoreSettings();
    ViewState currentViewState() const;
    void recordViewState();
    void applyViewState(const ViewState& s);
    // The 3D view (and the hosted one) to `c`'s view of the volume at their own image sizes; renders.
    void setViewCamera(Camera c);
    void refreshUndoActions();
    // The render size that fills `view` at one image pixel per device pixel: its shorter side (the
    // square image is fitted into it), rounded up to 16 px so a resize drag is not a render per pixel.
    static int fittedRenderSize(const QWidget& view);
    void refreshSizeBox();  // the size controls from renderSize_ and fitSize_, without feedback
    void onRendered(std::shared_ptr<const RenderOutput> out);
    void refreshDisplayed();
    void refreshHostedView();  // the hosted view's scene and tone map from last_
    void useHostedView(bool on);
    void refreshEditor();
    void refreshTitle();
    // The gallery: restarted for a new study or display when it is shown (else when it next is).
    void refreshGallery();
    void refreshGalleryTone();  // a new preview screen, tone map or exposure
    Camera viewCamera() const;  // the 3D view's camera (the hosted view's while it is active)
    void refreshFocusRangeLabel();  // the focus range's line under the TF editor
    void refreshBudget();
    // Processes the last full frame for the display (off the GUI thread) when it, the factorization or
    // (force) the output windows changed; a preview changes none of them. The GUI never waits for a
    // processing still running: the newest request starts when it ends.
    void refreshOutputWindow(bool force = false);
    void startDisplayProcessing();
    void refreshOutputStatus();
    // The display check beside the output settings: the frame's JND error and its warnings.
    void showDisplayCheck(const DisplayFrame& frame);
    void refreshProfileLists();
    void refreshMeasurements();
    TransferFunction defaultTf(Operator op) const;
    void tfChanged(bool dragging);
    void showError(const QString& message);

    // State
    ProfileLibrary library_;
    std::shared_ptr<const DisplayProfile> profile_, screenProfile_;
    std::shared_ptr<const Volume> volume_;
    std::shared_ptr<const DerivedFields> fields_;
    std::string patientName_, patientId_, seriesLabel_;
    SceneStudy study_;  // how to read the open study again (a saved scene's reference)
    bool showPhi_ = false;
    Operator op_ = Operator::Dvr;
    std::map<Operator, TransferFunction> tfs_;
    bool focusContext_ = false;
    double budget_ = 400;
    std::optional<ValueRange> focusRange_;
    mutable std::optional<std::optional<ValueRange>> otsuFocus_;  // computed on first use for the open study
    bool pendingImageEqualize_ = false;
    ToneMap toneMap_ = ToneMap::LogLinear;
    double exposure_ = 0;
    int renderSize_ = 384;
    bool fitSize_ = true;
    ViewHistory<ViewState> history_;
    bool restoringView_ = false;
    QAction *undoAction_ = nullptr, *redoAction_ = nullptr;
    // Seconds per pixel of the last preview of each operator (bind and render, at the preview step),
    // for the open study and renderer: what previewSize() sizes the next one by.
    std::map<Operator, double> previewCost_;
    bool shading_ = false;
    Cuts cuts_;
    std::vector<HalfSpace> clips_;  // placed by clipAtSlicePlane
    double shadingLimit_ = Shading{}.limit_jnd;  // JND (Shading::limit_jnd); a preset may set it
    double referenceMm_ = 0;    // BindOptions::reference_mm; a preset may set it
    bool sumFillsBudget_ = true;
    std::optional<Operator> lookOp_;  // the operator of the preset that set referenceMm_ and the shading
    QString presetName_;
    std::optional<EqualizeSummary> lastEqualize_;
    // The TF a new study starts with: the clinical CT preset for HU data, else defaultTf().
    void applyInitialTf();
    void setShading(bool on, double limitJnd);  // the checkbox follows, without a render
    std::unique_ptr<RenderController> controller_;
    std::shared_ptr<const RenderOutput> last_, lastFull_;
    QImage displayed_;
    QString lastError_;
    QFutureWatcher<void> outputWatcher_, fieldsWatcher_;
    quint64 processedId_ = 0;  // the full frame (RenderOutput::id) last sent to display processing
    FactorizationMethod processedMethod_ = FactorizationMethod::JndOptimal;
    bool processingPending_ = false;

    // Widgets
    RenderView* view_ = nullptr;
    VtkGlView* glView_ = nullptr;
    QLabel* warningsBanner_ = nullptr;
    QAction* neuroAction_ = nullptr;
    QStringList warnings_;  // the open study's import warnings, all of them
    bool loading_ = false;  // a study is loading: the views are stale
    QStackedWidget* view3d_ = nullptr;
    quint64 hostedSceneId_ = 0;    // the output whose tables the hosted view renders
    quint64 hostedCameraJob_ = 0;  // a full render for a camera the hosted view already shows
    TfEditor* editor_ = nullptr;
    SliceView* slices_[3] = {nullptr, nullptr, nullptr};
    QSplitter* sliceColumn_ = nullptr;
    Vec3 cursor_{};
    QListWidget* measurementsList_ = nullptr;
    QActionGroup* toolGroup_ = nullptr;
    ImportDialog* import_ = nullptr;
    QueryRetrieveDialog* queryRetrieve_ = nullptr;
    SendDialog* send_ = nullptr;
    std::filesystem::path dicomInstance_;  // an instance of the open DICOM series; empty for other sources
    OutputWindow* output_ = nullptr;
    OutputWindow* backlight_ = nullptr;
    ScreenDither outputDither_ = ScreenDither::Ordered;
    CalibrationWindow* calibration_ = nullptr;
    PresetGallery* gallery_ = nullptr;
    QDockWidget* galleryDock_ = nullptr;
    bool galleryStale_ = true;  // its thumbnails are not of the open study and display
    QComboBox* factorizationBox_ = nullptr;
    QLabel* displayCheck_ = nullptr;
    FactorizationMethod factorization_ = FactorizationMethod::JndOptimal;
    QComboBox *operatorBox_ = nullptr, *profileBox_ = nullptr, *toneMapBox_ = nullptr, *channelBox_ = nullptr,
              *screenBox_ = nullptr, *wlPresetBox_ = nullptr, *rendererBox_ = nullptr;
    QLabel *budgetLabel_ = nullptr, *budgetStatus_ = nullptr, *exposureLabel_ = nullptr, *budgetValue_ = nullptr,
           *renderInfo_ = nullptr, *volumeInfo_ = nullptr, *outputStatus_ = nullptr;
    QSlider *exposureSlider_ = nullptr, *budgetSlider_ = nullptr;
    QCheckBox *fcBox_ = nullptr, *shadingBox_ = nullptr, *sumMaxBox_ = nullptr;
    QPushButton *otsuButton_ = nullptr, *wholeTfButton_ = nullptr;
    QLabel* focusRangeLabel_ = nullptr;
    QProgressBar* progress_ = nullptr;
    QPushButton* cancelButton_ = nullptr;
    QSpinBox* sizeBox_ = nullptr;
    QCheckBox* fitSizeBox_ = nullptr;
    QTimer* fitTimer_ = nullptr;  // coalesces a resize drag into one new render size
    QDoubleSpinBox *windowBox_ = nullptr, *levelBox_ = nullptr;
    QDoubleSpinBox* cropBoxes_[6] = {};  // x lo, x hi, y lo, …
    QDoubleSpinBox* slabBox_ = nullptr;
    QComboBox* slabPlaneBox_ = nullptr;
    std::optional<Vec3> slabNormal_;  // the slab's normal (nullopt: the viewing direction)
    QCheckBox *cropCheck_ = nullptr, *showCropCheck_ = nullptr;
    QAction* showCropAction_ = nullptr;
    CropBoxHandles* cropHandles_ = nullptr;
    QTimer* cutsSettle_ = nullptr;  // the full frame after a crop or slab change settles
    QLabel* cutsInfo_ = nullptr;
    QAction* phiAction_ = nullptr;
};

}  // namespace hdrvr::viewer
