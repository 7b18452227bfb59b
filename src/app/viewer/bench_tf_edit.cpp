#include "app/viewer/bench_tf_edit.h"

#include "app/viewer/crop_box_handles.h"
#include "app/viewer/main_window.h"
#include "app/viewer/render_view.h"
#include "app/viewer/tf_editor.h"
#include "render/renderer_registry.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif

#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QMouseEvent>
#include <QStringList>
#include <QTimer>
#include <QWheelEvent>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace hdrvr::viewer {

namespace {
// Waits for the window's next imageUpdated(preview == want); returns milliseconds since `t`, or −1.
// Runs an event loop until the slot that `connect` hooks up calls its `quit`, or timeoutMs passes.
template <class Connect>
void runUntil(int timeoutMs, Connect connect) {
    QEventLoop loop;
    const QMetaObject::Connection c = connect(loop, [&loop] { loop.quit(); });
    QTimer::singleShot(timeoutMs, &loop, &QEventLoop::quit);
    loop.exec();
    QObject::disconnect(c);
}

double waitForImage(MainWindow& w, bool want, const QElapsedTimer& t, int timeoutMs = 120000) {
    double ms = -1;
    runUntil(timeoutMs, [&](QEventLoop& loop, auto quit) {
        return QObject::connect(&w, &MainWindow::imageUpdated, &loop, [&, quit](bool preview) {
            if (preview == want) {
                ms = double(t.nsecsElapsed()) / 1e6;
                quit();
            }
        });
    });
    return ms;
}

#ifdef HDRVR_VIEWER_VTK
// Waits for the first frame painted after `before` (EmbeddedView::framesPainted) that is (lod) or is
// not (full quality) at level of detail; ms since `t` (when it is seen), or −1.
double waitForHostedFrame(VtkGlView& v, bool lod, const QElapsedTimer& t, int before, int timeoutMs = 120000) {
    if (v.embedded().framesPainted() > before && v.embedded().lastWasInteractive() == lod)
        return double(t.nsecsElapsed()) / 1e6;
    double ms = -1;
    runUntil(timeoutMs, [&](QEventLoop& loop, auto quit) {
        return QObject::connect(&v, &VtkGlView::framePainted, &loop, [&, quit](bool levelOfDetail) {
            if (levelOfDetail == lod && v.embedded().framesPainted() > before) {
                ms = double(t.nsecsElapsed()) / 1e6;
                quit();
            }
        });
    });
    return ms;
}
#endif

void send(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButtons buttons) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), Qt::LeftButton, buttons, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

// The benchmark's one JSON object on stdout; the exit code.
int printResult(const std::string& json) {
    std::printf("%s\n", json.c_str());
    std::fflush(stdout);
    return 0;
}

double median(std::vector<double> v) {
    if (v.empty()) return -1;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
}  // namespace

int runTfEditBenchmark(MainWindow& w, int repeats, const QString& operators) {
    std::string json = "{\"benchmark\": \"tf-edit\", \"renderer\": \"" + w.rendererName().toStdString() +
                       "\", \"size\": " + std::to_string(w.renderSize()) +
                       ", \"threads\": " + std::to_string(QThread::idealThreadCount()) + ", \"operators\": [";
    bool first = true;
    for (const QString& name : operators.split(',', Qt::SkipEmptyParts)) {
        const Operator op = parseOperator(name.toStdString());
        w.setOperator(op);
        QElapsedTimer t0;
        t0.start();
        if (waitForImage(w, false, t0) < 0) return 1;  // the first full render of this operator
        TfEditor* ed = w.tfEditor();
        std::vector<double> preview, full;
        for (int i = 0; i < repeats; ++i) {
            const int mid = ed->pointCount() / 2;
            const QPointF p = ed->pointPosition(mid);
            const QPointF to = p + QPointF(0, (i % 2 == 0) ? -20 : 20);
            send(ed, QEvent::MouseButtonPress, p, Qt::LeftButton);
            QElapsedTimer t;
            t.start();
            send(ed, QEvent::MouseMove, to, Qt::LeftButton);
            preview.push_back(waitForImage(w, true, t));
            t.restart();
            send(ed, QEvent::MouseButtonRelease, to, Qt::NoButton);
            full.push_back(waitForImage(w, false, t));
        }
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s{\"operator\": \"%s\", \"repeats\": %d, \"preview_size\": %d, \"preview_ms_median\": %.1f, "
                      "\"preview_ms_max\": %.1f, \"full_ms_median\": %.1f, \"full_ms_max\": %.1f}",
                      first ? "" : ", ", toString(op), repeats, w.previewSize(), median(preview),
                      *std::max_element(preview.begin(), preview.end()), median(full),
                      *std::max_element(full.begin(), full.end()));
        json += buf;
        first = false;
    }
    return printResult(json + "]}");
}

int runInteractionBenchmark(MainWindow& w, int repeats) {
    QElapsedTimer t0;
    t0.start();
    if (waitForImage(w, false, t0) < 0) return 1;  // the study's first full frame
    RenderView* view = w.renderView();
    const int size = w.renderSize();
    const QString profile = QString::fromStdString(w.profile().name());
    const QString otherProfile = profile == "hdr-led-8500" ? "hdr-projector-2700" : "hdr-led-8500";
    const QPointF c(view->width() / 2.0, view->height() / 2.0);
    struct Interaction {
        const char* name;
        std::function<void(int)> act;  // repetition i
    };
    const std::vector<Interaction> interactions = {
        {"wheel-zoom", [&](int i) {
             QWheelEvent e(c, view->mapToGlobal(c), QPoint(), QPoint(0, i % 2 ? -120 : 120), Qt::NoButton,
                           Qt::NoModifier, Qt::NoScrollPhase, false);
             QApplication::sendEvent(view, &e);
         }},
        {"rotate-drag", [&](int i) {
             const QPointF to = c + QPointF(i % 2 ? -15 : 15, 0);
             send(view, QEvent::MouseButtonPress, c, Qt::LeftButton);
             send(view, QEvent::MouseMove, to, Qt::LeftButton);
             send(view, QEvent::MouseButtonRelease, to, Qt::NoButton);
         }},
        {"operator-change", [&](int i) { w.setOperator(i % 2 ? Operator::Dvr : Operator::MaxValue); }},
        {"display-change", [&](int i) { w.setProfile(i % 2 ? profile : otherProfile); }},
        {"image-size-change", [&](int i) { w.setRenderSize(i % 2 ? size : std::max(64, size - 64)); }},
        // The crop box's superior face dragged by its handle 20 px down (and back up): press, move,
        // the first image, release (the full frame).
        {"crop-drag", [&](int i) {
             w.setCropBoxShown(true);
             const auto h = w.cropHandles()->handlePosition(5, view->viewFrame());
             if (!h) return;  // no full frame follows: the benchmark fails
             const QPointF to = *h + QPointF(0, i % 2 ? -20 : 20);
             QElapsedTimer t;
             t.start();
             send(view, QEvent::MouseButtonPress, *h, Qt::LeftButton);
             send(view, QEvent::MouseMove, to, Qt::LeftButton);
             waitForImage(w, true, t);
             send(view, QEvent::MouseButtonRelease, to, Qt::NoButton);
         }},
    };
    std::string json = "{\"benchmark\": \"interactions\", \"renderer\": \"" + w.rendererName().toStdString() +
                       "\", \"size\": " + std::to_string(size) + ", \"operator\": \"" + toString(w.currentOperator()) +
                       "\", \"threads\": " + std::to_string(QThread::idealThreadCount()) + ", \"interactions\": [";
    bool first = true;
    for (const Interaction& it : interactions) {
        std::vector<double> preview, full;
        for (int i = 0; i < 2 * repeats; ++i) {  // even: there, odd: back
            QElapsedTimer t;
            t.start();
            double firstImage = -1, fullImage = -1;
            auto c1 = QObject::connect(&w, &MainWindow::imageUpdated, &w, [&](bool isPreview) {
                if (firstImage < 0) firstImage = double(t.nsecsElapsed()) / 1e6;
                if (!isPreview) fullImage = double(t.nsecsElapsed()) / 1e6;
            });
            it.act(i);
            runUntil(120000, [&](QEventLoop& loop, auto quit) {
                return QObject::connect(&w, &MainWindow::imageUpdated, &loop, [&, quit](bool isPreview) {
                    if (!isPreview && w.lastOutput()->id == w.latestRenderId()) quit();
                });
            });
            QObject::disconnect(c1);
            if (fullImage < 0) return 1;
            preview.push_back(firstImage);
            full.push_back(fullImage);
        }
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s{\"interaction\": \"%s\", \"repeats\": %d, \"first_image_ms_median\": %.1f, "
                      "\"first_image_ms_max\": %.1f, \"full_ms_median\": %.1f, \"full_ms_max\": %.1f}",
                      first ? "" : ", ", it.name, int(preview.size()), median(preview),
                      *std::max_element(preview.begin(), preview.end()), median(full),
                      *std::max_element(full.begin(), full.end()));
        json += buf;
        first = false;
    }
    return printResult(json + "]}");
}

int runHostedViewBenchmark(MainWindow& w, int repeats, const QString& operators) {
#ifdef HDRVR_VIEWER_VTK
    w.setRenderer(kVtkGpuName);
    VtkGlView* v = w.hostedView();
    if (!v || !w.hostedViewActive()) {
        std::fprintf(stderr, "hdrvr-viewer: bench: the hosted VTK view is not available\n");
        return 1;
    }
    // Times the view's own frames: level of detail (what the GUI thread pays while dragging) and a
    // full-quality frame ray cast in the widget (what the render worker pays for the frame the viewer
    // hands to the view).
    v->setDeferFullQuality(false);
    QElapsedTimer t0;
    t0.start();
    std::string json;
    bool first = true;
    for (const QString& name : operators.split(',', Qt::SkipEmptyParts)) {
        const Operator op = parseOperator(name.toStdString());
        const int before = v->embedded().framesPainted();
        w.setOperator(op);
        // The first full-quality frame with this operator's tables (the controller binds them).
        if (waitForImage(w, false, t0) < 0 || waitForHostedFrame(*v, false, t0, before) < 0) {
            std::fprintf(stderr, "hdrvr-viewer: bench: no hosted frame for %s; %s\n", toString(op),
                         v->lastError().toUtf8().constData());
            return 1;
        }
        if (first) {
            json = "{\"benchmark\": \"hosted-view\", \"gl_renderer\": \"" + v->embedded().glRenderer() +
                   "\", \"width\": " + std::to_string(v->embedded().camera().width) +
                   ", \"height\": " + std::to_string(v->embedded().camera().height) +
                   ", \"lod_factor\": " + std::to_string(VtkGlView::lodFactor) + ", \"operators\": [";
        }
        std::vector<double> lod, full, lodRender;
        // The longest paint on the GUI thread (the event loop waits for it): the responsiveness figure.
        double paintMax = 0;
        auto painted = QObject::connect(v, &VtkGlView::framePainted, v, [&](bool) {
            paintMax = std::max(paintMax, v->embedded().lastFrameSeconds() * 1e3);
        });
        const QPointF c(v->width() / 2.0, v->height() / 2.0);
        for (int i = 0; i < repeats; ++i) {
            const QPointF to = c + QPointF((i % 2 == 0) ? 12 : -12, 0);
            send(v, QEvent::MouseButtonPress, c, Qt::LeftButton);
            QElapsedTimer t;
            t.start();
            int n = v->embedded().framesPainted();
            send(v, QEvent::MouseMove, to, Qt::LeftButton);
            lod.push_back(waitForHostedFrame(*v, true, t, n));
            lodRender.push_back(v->embedded().lastRenderSeconds() * 1e3);
            t.restart();
            n = v->embedded().framesPainted();
            send(v, QEvent::MouseButtonRelease, to, Qt::NoButton);
            full.push_back(waitForHostedFrame(*v, false, t, n));
            waitForImage(w, false, t);  // the controller's float result for this camera, before the next drag
        }
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s{\"operator\": \"%s\", \"repeats\": %d, \"lod_ms_median\": %.1f, \"lod_ms_max\": %.1f, "
                      "\"lod_render_ms_median\": %.1f, \"full_ms_median\": %.1f, \"full_ms_max\": %.1f, "
                      "\"gui_paint_ms_max\": %.1f}",
                      first ? "" : ", ", toString(op), repeats, median(lod), *std::max_element(lod.begin(), lod.end()),
                      median(lodRender), median(full), *std::max_element(full.begin(), full.end()), paintMax);
        QObject::disconnect(painted);
        json += buf;
        first = false;
    }
    return printResult(json + "]}");
#else
    (void)w;
    (void)repeats;
    (void)operators;
    std::fprintf(stderr, "hdrvr-viewer: bench: this build has no VTK (no hosted view)\n");
    return 1;
#endif
}

}  // namespace hdrvr::viewer
