#include "app/viewer/bench_tf_edit.h"

#include "app/viewer/main_window.h"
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

#include <algorithm>
#include <cstdio>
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

double median(std::vector<double> v) {
    if (v.empty()) return -1;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
}  // namespace

int runTfEditBenchmark(MainWindow& w, int repeats, const QString& operators) {
    std::string json = "{\"benchmark\": \"tf-edit\", \"renderer\": \"" + w.rendererName().toStdString() +
                       "\", \"size\": " + std::to_string(w.renderSize()) +
                       ", \"preview_size\": " + std::to_string(std::max(32, w.renderSize() / 3)) +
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
                      "%s{\"operator\": \"%s\", \"repeats\": %d, \"preview_ms_median\": %.1f, \"preview_ms_max\": %.1f, "
                      "\"full_ms_median\": %.1f, \"full_ms_max\": %.1f}",
                      first ? "" : ", ", toString(op), repeats, median(preview),
                      *std::max_element(preview.begin(), preview.end()), median(full),
                      *std::max_element(full.begin(), full.end()));
        json += buf;
        first = false;
    }
    json += "]}";
    std::printf("%s\n", json.c_str());
    std::fflush(stdout);
    return 0;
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
    json += "]}";
    std::printf("%s\n", json.c_str());
    std::fflush(stdout);
    return 0;
#else
    (void)w;
    (void)repeats;
    (void)operators;
    std::fprintf(stderr, "hdrvr-viewer: bench: this build has no VTK (no hosted view)\n");
    return 1;
#endif
}

}  // namespace hdrvr::viewer
