#include "app/viewer/bench_tf_edit.h"

#include "app/viewer/main_window.h"
#include "app/viewer/tf_editor.h"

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
double waitForImage(MainWindow& w, bool want, const QElapsedTimer& t, int timeoutMs = 120000) {
    QEventLoop loop;
    double ms = -1;
    auto c = QObject::connect(&w, &MainWindow::imageUpdated, &loop, [&](bool preview) {
        if (preview == want) {
            ms = double(t.nsecsElapsed()) / 1e6;
            loop.quit();
        }
    });
    QTimer::singleShot(timeoutMs, &loop, &QEventLoop::quit);
    loop.exec();
    QObject::disconnect(c);
    return ms;
}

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

}  // namespace hdrvr::viewer
