// hdrvr-viewer: the Qt6 workstation. `hdrvr-viewer [PATH]` opens a folder, DICOMDIR or file (the
// series browser; a single loadable series opens directly); with no PATH the built-in phantom.
#include "app/renderers.h"
#include "app/viewer/bench_tf_edit.h"
#include "app/viewer/import_dialog.h"
#include "app/viewer/main_window.h"
#include "app/viewer/show_image.h"
#include "app/viewer/volume_import.h"
#include "app/viewer/workstation_style.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif

#include "core/error.h"
#include "render/operators.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QGuiApplication>
#include <QTimer>

#include <cstdio>

#ifndef HDRVR_VERSION
#define HDRVR_VERSION "unknown"
#endif

int main(int argc, char** argv) {
#ifdef HDRVR_VIEWER_VTK
    hdrvr::viewer::setHostedViewSurfaceFormat();  // before the QApplication (toolchain.md §5)
#endif
    QApplication app(argc, argv);
    QApplication::setOrganizationName("hdrvr");
    QApplication::setApplicationName("hdrvr-viewer");
    QApplication::setApplicationVersion(HDRVR_VERSION);
    hdrvr::viewer::applyWorkstationStyle(app);

    QCommandLineParser cl;
    cl.setApplicationDescription(
        "hdrvr-viewer — volume rendering for HDR displays with JND-space transfer functions\n\n"
        "Orientation: slices are resampled in patient space and shown in the radiological convention (axial seen "
        "from the feet: anterior up, the patient's right on the viewer's left; coronal: superior up, the patient's "
        "right on the left; sagittal: superior up, anterior on the left), with the letters at their edges. The 3D "
        "view at azimuth 0, elevation 0 faces the patient (the patient's left on the viewer's right, superior up); "
        "the marker in its corner shows L/R, A/P and S/I as the camera turns.");
    cl.addHelpOption();
    cl.addVersionOption();
    cl.addPositionalArgument("path", "DICOM folder, DICOMDIR, file, Stanford CT head folder or FILE:WxHxD:TYPE");
    QCommandLineOption profile("profile", "Display profile (name or .json).", "name");
    QCommandLineOption op("operator", QString::fromStdString(hdrvr::operatorNameList() + "."), "name");
    QCommandLineOption renderer("renderer", QString::fromStdString(hdrvr::app::renderers().help() + "."), "name");
    QCommandLineOption size("size", "Full-quality image size in pixels (square).", "px");
    QCommandLineOption neurological("neurological", "Slices in the neurological convention (the patient's right on the right).");
    QCommandLineOption bench("bench-tf-edit", "Benchmark: time from a TF edit to the updated image (preview and full), then exit.");
    QCommandLineOption benchHosted("bench-hosted-view",
                                   "Benchmark: frame time of the hosted VTK view (level of detail while dragging, full quality after), then exit.");
    QCommandLineOption benchInteractions("bench-interactions",
                                         "Benchmark: time from each view change (wheel zoom, rotate, operator, display, image size, crop-box handle drag) "
                                         "to the first image and to the full frame, then exit.");
    QCommandLineOption repeats("repeats", "Benchmark repetitions per operator (default 5).", "n", "5");
    QCommandLineOption benchOps("bench-operators", "Benchmark operators, comma-separated (default dvr,sum-value,max-value).",
                                "list", "dvr,sum-value,max-value");
    QCommandLineOption show("show",
                            "Show a drive image (PNG as `hdrvr present` writes them: 16-bit with the code in the high bits and "
                            "sBIT naming its bits, or 8-bit) full screen, 1:1, until Esc. Its bits: sBIT, else --profile's drive "
                            "bits, else the bits its samples use.",
                            "file.png");
    QCommandLineOption screenOpt("screen", "Screen (0, 1, …) for --show; default the last.", "n");
    QCommandLineOption dither("dither",
                              "Where the screen has fewer bits than the codes (depth 24): nearest, ordered (default) or "
                              "ordered-temporal.",
                              "name", "ordered");
    QCommandLineOption smoke("smoke-test", "Start, open the built-in phantom, render one full-quality frame, exit 0 (install checks).");
    cl.addOptions({profile, op, renderer, size, neurological, bench, benchHosted, benchInteractions, repeats, benchOps, show, screenOpt, dither, smoke});
    cl.process(app);
    if (cl.isSet(show)) {
        try {
            hdrvr::viewer::ShowOptions o;
            o.file = cl.value(show).toStdString();
            if (cl.isSet(profile)) o.profile = cl.value(profile).toStdString();
            if (cl.isSet(screenOpt)) {
                bool ok = false;
                o.screen = cl.value(screenOpt).toInt(&ok);
                if (!ok || o.screen < 0 || o.screen >= QGuiApplication::screens().size())
                    throw hdrvr::InputError("--screen '" + cl.value(screenOpt).toStdString() + "': expected 0 … " +
                                            std::to_string(QGuiApplication::screens().size() - 1));
            }
            o.dither = hdrvr::parseScreenDither(cl.value(dither).toStdString());
            return hdrvr::viewer::runShow(o);
        } catch (const hdrvr::Error& e) {
            std::fprintf(stderr, "hdrvr-viewer: %s\n", e.what());
            return 3;
        }
    }
    // The benchmark runs with default preferences and never touches the user's.
    const bool benchmark = cl.isSet(bench) || cl.isSet(benchHosted) || cl.isSet(benchInteractions);
    if (benchmark) QApplication::setApplicationName("hdrvr-viewer-bench");

    try {
        hdrvr::viewer::MainWindow w;
        if (cl.isSet(profile)) w.setProfile(cl.value(profile));
        if (cl.isSet(op)) w.setOperator(hdrvr::parseOperator(cl.value(op).toStdString()));
        if (cl.isSet(size)) w.setRenderSize(cl.value(size).toInt());
        if (cl.isSet(neurological)) w.setSliceConvention(hdrvr::SliceConvention::Neurological);
        if (cl.isSet(renderer)) {
            // InputError for an unknown name, listing those of this build.
            const std::string name = hdrvr::app::renderers().find(cl.value(renderer).toStdString()).name;
            w.setRenderer(QString::fromStdString(name));
        }
        w.show();
        const QStringList args = cl.positionalArguments();
        if (benchmark) {
            // The benchmark's volume: PATH (its first volume series, loaded before timing) or the phantom.
            if (args.isEmpty()) {
                w.openDefaultVolume();
            } else {
                const auto scan = hdrvr::viewer::scanForSeries(args.front().toStdString());
                int pick = -1;
                for (int i = 0; i < int(scan.series.size()) && pick < 0; ++i)
                    if (scan.series[i].kind == "volume" || scan.series[i].kind == "raw") pick = i;
                if (pick < 0) throw hdrvr::InputError("bench: no volume series in '" + args.front().toStdString() + "'");
                w.openVolume(std::make_shared<const hdrvr::viewer::LoadedSeries>(hdrvr::viewer::loadScannedSeries(scan, pick)));
            }
            if (cl.isSet(benchInteractions))
                return hdrvr::viewer::runInteractionBenchmark(w, std::max(1, cl.value(repeats).toInt()));
            if (cl.isSet(benchHosted))
                return hdrvr::viewer::runHostedViewBenchmark(w, std::max(1, cl.value(repeats).toInt()), cl.value(benchOps));
            return hdrvr::viewer::runTfEditBenchmark(w, std::max(1, cl.value(repeats).toInt()), cl.value(benchOps));
        }
        if (cl.isSet(smoke)) {
            // Exit 0 on the first full-quality frame, 1 on a render failure, 2 after 120 s with neither.
            QObject::connect(&w, &hdrvr::viewer::MainWindow::imageUpdated, &app, [](bool preview) {
                if (!preview) QApplication::exit(0);
            });
            QObject::connect(&w, &hdrvr::viewer::MainWindow::renderFailed, &app, [](const QString& m) {
                std::fprintf(stderr, "hdrvr-viewer: render failed: %s\n", m.toUtf8().constData());
                QApplication::exit(1);
            });
            QTimer::singleShot(120000, &app, [] { QApplication::exit(2); });
            w.openDefaultVolume();
            const int rc = app.exec();
            std::printf("hdrvr-viewer: smoke test %s\n", rc == 0 ? "passed" : "failed");
            return rc;
        }
        if (args.isEmpty()) {
            w.openDefaultVolume();
        } else {
            auto* dialog = w.showImport();
            QObject::connect(dialog, &hdrvr::viewer::ImportDialog::scanned, dialog, [dialog](int n) {
                if (n == 1) dialog->load(0);
            });
            dialog->scan(args.front());
        }
        return app.exec();
    } catch (const hdrvr::Error& e) {
        std::fprintf(stderr, "hdrvr-viewer: %s\n", e.what());
        return 3;
    }
}
