#include "app/viewer/render_controller.h"

#include "core/error.h"

#include <QMetaObject>
#include <QtConcurrent/QtConcurrent>

#include <chrono>

namespace hdrvr::viewer {

RenderController::RenderController(std::unique_ptr<VolumeRenderer> renderer, QObject* parent)
    : QObject(parent), renderer_(std::move(renderer)), name_(QString::fromStdString(renderer_->name())) {
    // One worker: a newer job waits for the cancelled one to unwind (a few rows of work).
    // The thread never expires, so a renderer that owns an OpenGL context (VtkGpuRenderer) is always
    // called from the same thread.
    pool_.setMaxThreadCount(1);
    pool_.setExpiryTimeout(-1);
    qRegisterMetaType<std::shared_ptr<const hdrvr::viewer::RenderOutput>>();
}

RenderController::~RenderController() {
    cancel();
    (void)QtConcurrent::run(&pool_, [this] {
        std::lock_guard lock(cacheMutex_);
        lastMax_.reset();
        renderer_.reset();  // on the worker thread, where its OpenGL context (if any) is current
    });
    pool_.waitForDone();
}

void RenderController::setRenderer(std::unique_ptr<VolumeRenderer> renderer) {
    cancel();
    name_ = QString::fromStdString(renderer->name());
    std::shared_ptr<VolumeRenderer> next(std::move(renderer));
    (void)QtConcurrent::run(&pool_, [this, next] {
        std::lock_guard lock(cacheMutex_);
        lastMax_.reset();
        renderer_ = next;
    });
}

std::uint64_t RenderController::submit(RenderJob job) {
    const std::uint64_t id = ++latest_;
    ++running_;
    (void)QtConcurrent::run(&pool_, [this, id, job = std::move(job)]() mutable { run(id, std::move(job)); });
    return id;
}

void RenderController::cancel() { ++latest_; }

void RenderController::run(std::uint64_t id, RenderJob job) {
    struct Done {
        std::atomic<int>& n;
        ~Done() { --n; }
    } done{running_};
    if (id != latest_.load()) {  // superseded before it started
        QMetaObject::invokeMethod(this, [this, id] { emit cancelled(id); }, Qt::QueuedConnection);
        return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto out = std::make_shared<RenderOutput>();
    out->id = id;
    out->preview = job.preview;
    out->op = job.op;
    out->camera = job.camera;
    out->cuts = job.settings.cuts;
    out->profile = job.profile;
    out->renderer = renderer_->name();
    auto lastEmit = std::chrono::steady_clock::now();
    job.settings.progress = [this, id, &lastEmit](double f, std::string_view) {
        if (id != latest_.load()) return false;
        const auto now = std::chrono::steady_clock::now();
        if (now - lastEmit > std::chrono::milliseconds(50) || f >= 1.0) {
            lastEmit = now;
            QMetaObject::invokeMethod(this, [this, id, f] { emit progress(id, f); }, Qt::QueuedConnection);
        }
        return true;
    };
    try {
        out->tf = job.focusContext ? focusContextRemap(job.tf, *job.fields, *job.profile, *job.focusContext) : job.tf;
        out->tables = bind(out->tf, *job.profile, job.op, *job.fields, job.bind);
        std::shared_ptr<const RenderOutput> previous;
        if (kindOf(job.op) == OperatorKind::Max) {
            std::lock_guard lock(cacheMutex_);
            if (lastMax_ && lastMaxFields_ == job.fields && lastMax_->op == job.op &&
                lastMax_->camera == job.camera && lastMax_->cuts == job.settings.cuts && !job.preview)
                previous = lastMax_;
        }
        if (job.lead && !previous && !job.preview) {
            auto quick = std::make_shared<RenderOutput>(*out);
            quick->preview = true;
            quick->camera = job.lead->camera;
            RenderSettings s = job.lead->settings;
            s.progress = [this, id](double, std::string_view) { return id == latest_.load(); };
            quick->result = renderer_->render(*job.fields, out->tables, quick->camera, s);
            quick->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::shared_ptr<const RenderOutput> shown = quick;
            QMetaObject::invokeMethod(this, [this, shown] { if (shown->id == latest_.load()) emit finished(shown); },
                                      Qt::QueuedConnection);
        }
        if (previous) {
            out->result = previous->result;
            out->result.luminance = applyMaxTf(previous->result, out->tables);
            out->reusedMaxima = true;
        } else {
            out->result = renderer_->render(*job.fields, out->tables, job.camera, job.settings);
        }
        if (kindOf(job.op) == OperatorKind::Max && !job.preview && !out->reusedMaxima) {
            std::lock_guard lock(cacheMutex_);
            lastMax_ = out;
            lastMaxFields_ = job.fields;
        }
    } catch (const Cancelled&) {
        QMetaObject::invokeMethod(this, [this, id] { emit cancelled(id); }, Qt::QueuedConnection);
        return;
    } catch (const std::exception& e) {
        const QString msg = QString::fromStdString(e.what());
        QMetaObject::invokeMethod(this, [this, id, msg] { if (id == latest_.load()) emit failed(id, msg); },
                                  Qt::QueuedConnection);
        return;
    }
    out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::shared_ptr<const RenderOutput> result = out;
    QMetaObject::invokeMethod(this, [this, result] {
        if (result->id == latest_.load()) emit finished(result);
        else emit cancelled(result->id);
    }, Qt::QueuedConnection);
}

}  // namespace hdrvr::viewer
