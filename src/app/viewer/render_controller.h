#pragma once
// Rendering off the GUI thread. The main window submits a RenderJob (everything the render needs,
// copied); the controller binds the TF and renders on its own worker thread, reports progress, and
// delivers the result on the GUI thread. Submitting a job cancels the one in flight (its progress
// callback returns false, so the renderer throws Cancelled); a stale result is never delivered.
// Max operators: when only the TF changed since the last full render of the same view and cuts, the new TF is
// applied to the projected maxima (applyMaxTf), exact and without rendering again.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "hdr/display/display_profile.h"
#include "render/auto_tf.h"
#include "render/camera.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"
#include "render/volume_renderer.h"
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#endif

#include <QObject>
#include <QThreadPool>


namespace hdrvr::viewer {

// A quick pass rendered and delivered (as a preview) before the job's own render, with the same bound
// tables: every change the user makes shows something within a fraction of a second, then the full frame.
struct LeadPass {
    Camera camera;
    RenderSettings settings;
};

struct RenderJob {
    std::shared_ptr<const DerivedFields> fields;
    std::shared_ptr<const DisplayProfile> profile;
    Operator op = Operator::Dvr;
    TransferFunction tf;  // levels in JND of `profile`
    // Focus+context (paper §4): applied to `tf` on the worker (it needs the gradient field).
    std::optional<FocusContextOptions> focusContext;
    BindOptions bind;
    Camera camera;
    RenderSettings settings;  // progress is set by the controller
    bool preview = false;     // level of detail while interacting
    // Progressive refinement for a full-quality job: rendered first unless the TF can be applied to
    // the previous projected maxima (that is exact and faster than any preview).
    std::optional<LeadPass> lead;
};

struct RenderOutput {
    std::uint64_t id = 0;
    bool preview = false;
    std::string renderer;    // VolumeRenderer::name() of the renderer that made it
    Operator op = Operator::Dvr;
    Camera camera;
    Cuts cuts;               // the cuts it was rendered with
    RenderResult result;
    RenderTables tables;
    TransferFunction tf;     // the TF bound (after focus+context)
    std::shared_ptr<const DisplayProfile> profile;
    std::string error;       // bind or render failure (InputError text); empty on success
    bool reusedMaxima = false;  // max operator: TF applied to the previous projected maxima
    double seconds = 0;      // submit → result ready (bind + render), on the worker
};

class RenderController : public QObject {
    Q_OBJECT
public:
    explicit RenderController(std::unique_ptr<VolumeRenderer> renderer, QObject* parent = nullptr);
    ~RenderController() override;

    // Cancels the job in flight (if any) and queues this one. Returns its id.
    std::uint64_t submit(RenderJob job);
    void cancel();  // cancels the job in flight; nothing is delivered for it
    bool busy() const { return running_.load() > 0; }
    std::uint64_t latestId() const { return latest_.load(); }
    QString rendererName() const { return name_; }
    // Replaces the renderer. The old one is destroyed and the new one used only on the worker thread
    // (a renderer that owns an OpenGL context must stay on one thread).
    void setRenderer(std::unique_ptr<VolumeRenderer> renderer);
    void waitForDone() { pool_.waitForDone(); }

signals:
    void progress(quint64 id, double fraction);
    void finished(std::shared_ptr<const hdrvr::viewer::RenderOutput> output);
    void failed(quint64 id, QString message);
    void cancelled(quint64 id);

private:
    void run(std::uint64_t id, RenderJob job);

    std::shared_ptr<VolumeRenderer> renderer_;  // touched on the worker thread only
    QString name_;
    QThreadPool pool_;
    std::atomic<std::uint64_t> latest_{0};
    std::atomic<int> running_{0};
    std::mutex cacheMutex_;
    std::shared_ptr<const RenderOutput> lastMax_;  // last full-quality max render
    std::shared_ptr<const DerivedFields> lastMaxFields_;
};

}  // namespace hdrvr::viewer
