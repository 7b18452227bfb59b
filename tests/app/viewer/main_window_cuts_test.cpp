// The Cuts dock in the real main window: the crop box set through its spin boxes cuts the render (the
// cropped-away part black, the rest still seen) and is drawn on the slice views; clip planes placed at
// a slice view's plane through the crosshair; the slab centred on the crosshair; Reset; a new study
// starts without cuts. The crop box's handles in the 3D view (a drag with real mouse events moves
// exactly that face, clamped at the volume's bounds and the opposite face, previews while it moves);
// the slab parallel to a slice plane. Screenshots go to build/artifacts/viewer_cuts*.png.
#include "qt_test_env.h"

#include "app/viewer/crop_box_handles.h"
#include "app/viewer/main_window.h"
#include "app/viewer/render_view.h"
#include "app/viewer/synthetic_head.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif
#include "render/mpr.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QCoreApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QImage>
#include <QLabel>
#include <QMouseEvent>
#include <QSettings>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;
using viewer_test::waitForFullRender;

namespace {

std::shared_ptr<const LoadedSeries> smallHead() {
    auto s = std::make_shared<LoadedSeries>();
    s->volume = std::make_shared<Volume>(syntheticHead(48));
    s->label = "synthetic head";
    return s;
}

size_t litPixels(const MainWindow& w) {
    const auto out = w.lastOutput();
    size_t n = 0;
    for (float L : out->result.luminance.data) n += L > float(out->tables.black_cd_m2) * 1.01f;
    return n;
}

// Pixels of the crop box's outline colour (render: slice_view.cpp) in a widget's grab.
int outlinePixels(QWidget* view) {
    const QImage img = view->grab().toImage();
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) n += img.pixel(x, y) == qRgb(230, 80, 230);
    return n;
}

TEST(MainWindowCuts, CropClipAndSlabFromTheCutsDock) {
    QSettings().clear();
    MainWindow w;
    w.resize(1500, 950);
    w.setRenderSize(128);
    w.show();
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_TRUE(w.cuts().empty());
    const size_t whole = litPixels(w);
    ASSERT_GT(whole, 1000u);
    EXPECT_EQ(outlinePixels(w.sliceView(SliceAxis::Axial)), 0);

    // Keep the patient's right half: x from the volume's low bound to its centre.
    auto* crop = w.findChild<QCheckBox*>("cropCheck");
    auto* xHi = w.findChild<QDoubleSpinBox*>("cropxHi");
    auto* xLo = w.findChild<QDoubleSpinBox*>("cropxLo");
    ASSERT_TRUE(crop && xHi && xLo);
    const CropBox bounds = volumeBounds(w.fields()->volume());
    EXPECT_NEAR(xLo->value(), bounds.lo[0], 0.05);  // the box starts at the volume's bounds
    EXPECT_NEAR(xHi->value(), bounds.hi[0], 0.05);
    const double centreX = volumeCentre(w.fields()->volume())[0];
    xHi->setValue(centreX);
    crop->setChecked(true);
    ASSERT_TRUE(waitForFullRender(w));
    ASSERT_TRUE(w.cuts().crop);
    EXPECT_NEAR(w.cuts().crop->hi[0], centreX, 0.05);
    EXPECT_TRUE(w.renderSettings(false).cuts.crop) << "renders take the cuts";
    const size_t half = litPixels(w);
    EXPECT_LT(half, whole * 3 / 4) << "about half of the head is cut away";
    EXPECT_GT(half, whole / 4);
    // The lower end follows an upper end moved below it: never an empty box.
    xHi->setValue(xLo->value() - 10);
    EXPECT_LE(xLo->value(), xHi->value());
    xHi->setValue(centreX);
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_GT(outlinePixels(w.sliceView(SliceAxis::Axial)), 50) << "the crop box's extent on the axial view";
    auto* dock = w.findChild<QDockWidget*>("cutsDock");
    ASSERT_TRUE(dock);
    dock->raise();  // (a tab beside the Measurements dock)
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts.png")));

    // A clip plane at the axial plane through the crosshair (keep superior), then the other side.
    const Vec3 at = w.crosshairPoint();
    w.clipAtSlicePlane(SliceAxis::Axial);
    ASSERT_EQ(w.cuts().clips.size(), 1u);
    EXPECT_EQ(w.cuts().clips[0].normal, (Vec3{0, 0, 1}));
    EXPECT_DOUBLE_EQ(w.cuts().clips[0].offset, at[2]);
    w.clipAtSlicePlane(SliceAxis::Coronal, true);
    ASSERT_EQ(w.cuts().clips.size(), 2u);
    EXPECT_EQ(w.cuts().clips[1].normal, (Vec3{0, -1, 0}));
    EXPECT_DOUBLE_EQ(w.cuts().clips[1].offset, -at[1]);
    for (int i = 0; i < 8; ++i) w.clipAtSlicePlane(SliceAxis::Sagittal);
    EXPECT_EQ(w.cuts().clips.size(), size_t(kMaxClipPlanes)) << "the oldest plane goes beyond the limit";
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_LT(litPixels(w), half);

    // The slab, centred on the crosshair.
    auto* slab = w.findChild<QDoubleSpinBox*>("slabThickness");
    ASSERT_TRUE(slab);
    slab->setValue(12.5);
    ASSERT_TRUE(w.cuts().slab);
    EXPECT_EQ(w.cuts().slab->thickness_mm, 12.5);
    EXPECT_EQ(w.cuts().slab->centre, at);
    EXPECT_FALSE(w.cuts().slab->normal) << "perpendicular to the viewing direction";
    EXPECT_TRUE(w.findChild<QLabel*>("cutsInfo")->text().contains("slab 12.5 mm"));

    // Reset: nothing cut, the whole head again.
    w.resetCuts();
    EXPECT_TRUE(w.cuts().empty());
    EXPECT_FALSE(crop->isChecked());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(litPixels(w), whole);
    EXPECT_EQ(outlinePixels(w.sliceView(SliceAxis::Axial)), 0);

    // A new study starts without cuts.
    w.clipAtSlicePlane(SliceAxis::Axial);
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_TRUE(w.cuts().empty());
    w.close();
}

void mouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

// A left drag from `from` by `delta` in three moves, with real mouse events; `midway` runs between
// the last move and the release.
void drag(QWidget* w, QPointF from, QPointF delta, const std::function<void()>& midway = {}) {
    mouse(w, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton);
    for (int i = 1; i <= 3; ++i) mouse(w, QEvent::MouseMove, from + delta * (i / 3.0), Qt::NoButton, Qt::LeftButton);
    if (midway) midway();
    mouse(w, QEvent::MouseButtonRelease, from + delta, Qt::LeftButton, Qt::NoButton);
}

CropBox dockBox(const MainWindow& w) {
    CropBox b;
    for (int d = 0; d < 3; ++d) {
        b.lo[d] = w.findChild<QDoubleSpinBox*>(QString("crop%1Lo").arg(QChar("xyz"[d])))->value();
        b.hi[d] = w.findChild<QDoubleSpinBox*>(QString("crop%1Hi").arg(QChar("xyz"[d])))->value();
    }
    return b;
}

// The handle drags of one 3D view (the CPU image view or the hosted GPU view), from the frontal
// orthographic camera at zoom 1: there the image's height spans the volume's bounding-sphere
// diameter (render/camera.h), so a drag of n pixels along an axis that lies in the image plane moves
// a face by n · 2R / H mm (H: the image's height in the widget). The spin boxes hold 0.1 mm, so a face
// is where the drag puts it within 0.05 mm.
// `all`: also the second face and the clamps (the hosted view, whose full frames llvmpipe ray casts at
// the view's size, checks the first drag and the rotation only: the handles are the same code).
void checkHandleDrags(MainWindow& w, QWidget* view, const std::function<ViewFrame()>& frame, const QString& shot,
                      bool all = true, int waitMs = 60000) {
    constexpr double kTolMm = 0.05;
    const Volume& vol = w.fields()->volume();
    const CropBox bounds = volumeBounds(vol);
    CropBoxHandles* handles = w.cropHandles();
    ASSERT_TRUE(handles->visible());
    ViewFrame f = frame();
    ASSERT_EQ(f.camera.azimuth_deg, 0);
    ASSERT_EQ(f.camera.elevation_deg, 0);
    ASSERT_EQ(f.camera.zoom, 1);
    const double mmPerPx = 2 * volumeRadius(vol) / f.imageRect.height();
    // Frontal view: the A/P faces' normals point along the view, their handles are hidden.
    EXPECT_FALSE(handles->handlePosition(2, f));
    EXPECT_FALSE(handles->handlePosition(3, f));
    for (int face : {0, 1, 4, 5}) ASSERT_TRUE(handles->handlePosition(face, f)) << face;

    // Hover: the handle lights up and the cursor says it can be dragged.
    const QPointF top = *handles->handlePosition(5, f);
    mouse(view, QEvent::MouseMove, top, Qt::NoButton, Qt::NoButton);
    EXPECT_EQ(handles->hovered(), 5);
    EXPECT_EQ(view->cursor().shape(), Qt::SizeVerCursor);

    // The superior face (z high, at the image's top) dragged 30 px down: 30 · 2R/H mm lower; every
    // other face stays; the crop turns on; previews while it moves, then the full frame.
    int previews = 0;
    auto conn = QObject::connect(&w, &MainWindow::imageUpdated, [&](bool preview) { previews += preview; });
    const quint64 before = w.latestRenderId();
    drag(view, top, {0, 30}, [&] {
        EXPECT_EQ(handles->dragged(), 5);
        EXPECT_GT(w.latestRenderId(), before) << "a crop drag renders while it moves";
        waitFor([&] { return previews > 0; }, waitMs);
        QCoreApplication::processEvents();
        EXPECT_TRUE(w.grab().save(viewer_test::artifactPath(shot + "_drag.png")));
    });
    ASSERT_TRUE(waitForFullRender(w, waitMs));
    QObject::disconnect(conn);
    EXPECT_GT(previews, 0) << "a preview before the full frame";
    ASSERT_TRUE(w.cuts().crop);
    EXPECT_TRUE(w.findChild<QCheckBox*>("cropCheck")->isChecked());
    EXPECT_NEAR(w.cuts().crop->hi[2], bounds.hi[2] - 30 * mmPerPx, kTolMm);
    EXPECT_EQ(w.lastOutput()->cuts, w.cuts()) << "the full frame has the dragged crop";
    EXPECT_NEAR(dockBox(w).hi[2], w.cuts().crop->hi[2], 1e-9) << "the spin box follows";
    for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(w.cuts().crop->lo[d], bounds.lo[d], kTolMm) << d;
        if (d != 2) {
            EXPECT_NEAR(w.cuts().crop->hi[d], bounds.hi[d], kTolMm) << d;
        }
    }

    // The patient's left face (x high, on the image's right in the frontal view) dragged 25 px left.
    if (all) {
        f = frame();
        drag(view, *handles->handlePosition(1, f), {-25, 3});  // the 3 px across the axis do nothing
        ASSERT_TRUE(waitForFullRender(w));
        EXPECT_NEAR(w.cuts().crop->hi[0], bounds.hi[0] - 25 * mmPerPx, kTolMm);
        EXPECT_NEAR(w.cuts().crop->hi[2], bounds.hi[2] - 30 * mmPerPx, kTolMm) << "the other faces stay";

        // Clamped: the superior face dragged far up stops at the volume's bound; the inferior face
        // dragged far up stops at the superior one (never an empty box).
        f = frame();
        drag(view, *handles->handlePosition(5, f), {0, -2000});
        EXPECT_NEAR(w.cuts().crop->hi[2], bounds.hi[2], kTolMm);
        f = frame();
        drag(view, *handles->handlePosition(4, f), {0, -2000});
        EXPECT_NEAR(w.cuts().crop->lo[2], w.cuts().crop->hi[2], kTolMm);
        f = frame();
        drag(view, *handles->handlePosition(4, f), {0, 4000});
        EXPECT_NEAR(w.cuts().crop->lo[2], bounds.lo[2], kTolMm);
        ASSERT_TRUE(waitForFullRender(w));
    }

    // A press away from every handle rotates as before and leaves the box alone.
    const Cuts kept = w.cuts();
    const QPointF corner(12, view->height() / 2.0);
    ASSERT_EQ(handles->handleAt(corner, frame()), -1);
    drag(view, corner, {40, 0});
    ASSERT_TRUE(waitForFullRender(w, waitMs));
    EXPECT_NE(frame().camera.azimuth_deg, 0);
    EXPECT_EQ(w.cuts(), kept);
}

TEST(MainWindowCuts, CropBoxHandlesInTheCpuViewMoveExactlyTheDraggedFace) {
    QSettings().clear();
    MainWindow w;
    w.resize(1500, 950);
    w.setRenderSize(128);
    w.show();
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_FALSE(w.cropBoxShown());
    w.findChild<QCheckBox*>("showCropBox")->setChecked(true);
    EXPECT_TRUE(w.cropBoxShown());
    RenderView* v = w.renderView();
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts_handles_cpu.png")));
    checkHandleDrags(w, v, [v] { return v->viewFrame(); }, "viewer_cuts_handles_cpu");
    // Turned: all six handles show, the edges behind the volume dashed.
    Camera turned = v->camera();
    turned.azimuth_deg = 35;
    turned.elevation_deg = 25;
    v->setCamera(turned);
    Cuts c = w.cuts();
    const CropBox bounds = volumeBounds(w.fields()->volume());
    c.crop = CropBox{{bounds.lo[0] + 20, bounds.lo[1] + 10, bounds.lo[2]}, {bounds.hi[0], bounds.hi[1] - 30, bounds.hi[2] - 25}};
    for (int d = 0; d < 3; ++d) {
        w.findChild<QDoubleSpinBox*>(QString("crop%1Lo").arg(QChar("xyz"[d])))->setValue(c.crop->lo[d]);
        w.findChild<QDoubleSpinBox*>(QString("crop%1Hi").arg(QChar("xyz"[d])))->setValue(c.crop->hi[d]);
    }
    ASSERT_TRUE(waitForFullRender(w));
    for (int face = 0; face < 6; ++face) EXPECT_TRUE(w.cropHandles()->handlePosition(face, v->viewFrame())) << face;
    mouse(v, QEvent::MouseMove, *w.cropHandles()->handlePosition(1, v->viewFrame()), Qt::NoButton, Qt::NoButton);
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts_handles_cpu_turned.png")));
    // A spin-box step: a preview of the new crop at once, the full frame once the value rests; the
    // box in the 3D view follows.
    int previews = 0;
    auto conn = QObject::connect(&w, &MainWindow::imageUpdated, [&](bool preview) { previews += preview; });
    auto* zHi = w.findChild<QDoubleSpinBox*>("cropzHi");
    const double zBefore = zHi->value();
    zHi->stepDown();
    ASSERT_TRUE(waitForFullRender(w));
    QObject::disconnect(conn);
    EXPECT_GT(previews, 0);
    EXPECT_NEAR(w.lastOutput()->cuts.crop->hi[2], zBefore - zHi->singleStep(), 1e-9);
    EXPECT_NEAR(w.cropHandles()->box().hi[2], zHi->value(), 1e-9);
    // Hidden: no handle takes a press.
    w.setCropBoxShown(false);
    EXPECT_EQ(w.cropHandles()->handleAt(v->rect().center(), v->viewFrame()), -1);
    EXPECT_FALSE(w.findChild<QCheckBox*>("showCropBox")->isChecked());
    w.close();
}

#ifdef HDRVR_VIEWER_VTK
TEST(MainWindowCuts, CropBoxHandlesInTheHostedGpuViewMoveExactlyTheDraggedFace) {
    QSettings().clear();
    MainWindow w;
    w.resize(1100, 700);  // a smaller 3D view: llvmpipe ray casts the hosted view's full frames at its size
    w.setRenderSize(128);
    w.show();
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    w.setRenderer("vtk-gpu");
    ASSERT_TRUE(waitForFullRender(w));
    ASSERT_TRUE(w.hostedViewActive());
    VtkGlView* v = w.hostedView();
    ASSERT_TRUE(waitFor([&] { return v->embedded().lastResult().luminance.pixels() > 0; }, 60000));
    // The hosted view's first full-quality paint asks the worker for the float frame: the drags start
    // once it is done (a GPU frame in flight cannot be cancelled, a preview would wait behind it).
    QCoreApplication::processEvents();
    ASSERT_TRUE(waitForFullRender(w, 240000));
    w.setCropBoxShown(true);
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts_handles_gpu.png")));
    checkHandleDrags(w, v, [v] { return v->viewFrame(); }, "viewer_cuts_handles_gpu", false, 240000);
    w.close();
}
#endif

TEST(MainWindowCuts, TheSlabLiesParallelToTheChosenSlicePlaneAndFollowsTheCrosshair) {
    QSettings().clear();
    MainWindow w;
    w.resize(1500, 950);
    w.setRenderSize(128);
    w.show();
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    auto* slab = w.findChild<QDoubleSpinBox*>("slabThickness");
    auto* plane = w.findChild<QComboBox*>("slabPlane");
    ASSERT_TRUE(slab && plane);
    EXPECT_FALSE(w.slabPlane()) << "the slab follows the camera by default";
    slab->setValue(20);
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_FALSE(w.cuts().slab->normal);
    for (SliceAxis a : {SliceAxis::Axial, SliceAxis::Sagittal, SliceAxis::Coronal}) {
        w.setSlabPlane(a);
        ASSERT_TRUE(w.cuts().slab);
        ASSERT_TRUE(w.cuts().slab->normal) << toString(a);
        EXPECT_EQ(*w.cuts().slab->normal, planeFrame(a).normal) << toString(a);
        EXPECT_EQ(plane->currentIndex(), int(a) + 1);
    }
    // Coronal: the normal is the A/P axis.
    const Vec3 n = *w.cuts().slab->normal;
    EXPECT_EQ(std::abs(n[1]), 1.0);
    EXPECT_EQ(n[0], 0.0);
    EXPECT_EQ(n[2], 0.0);
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(w.lastOutput()->cuts.slab, w.cuts().slab) << "renders take the slab's normal";

    // Seen from the side (azimuth 90°, orthographic, zoom 1) a 20 mm coronal slab is a band 20 mm
    // wide: 20 / (2R / width) columns, ±2 for the partly covered edge columns. A slab along the
    // viewing direction would show the whole head's profile instead.
    Camera side = w.renderView()->camera();
    side.azimuth_deg = 90;
    w.renderView()->setCamera(side);
    ASSERT_TRUE(waitForFullRender(w));
    auto litColumns = [&] {
        const Image& L = w.lastOutput()->result.luminance;
        const float black = float(w.lastOutput()->tables.black_cd_m2) * 1.01f;
        int columns = 0;
        for (int x = 0; x < L.width; ++x) {
            bool lit = false;
            for (int y = 0; y < L.height; ++y) lit |= L.data[size_t(y) * L.width + x] > black;
            columns += lit;
        }
        return columns;
    };
    const Volume& vol = w.fields()->volume();
    const double pxPerMm = w.lastOutput()->result.luminance.width / (2 * volumeRadius(vol));
    const int band = litColumns();
    EXPECT_NEAR(band, 20 * pxPerMm, 2.0);
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts_slab_coronal_side.png")));
    side.azimuth_deg = 30;
    side.elevation_deg = 15;
    w.renderView()->setCamera(side);
    ASSERT_TRUE(waitForFullRender(w));
    w.findChild<QDockWidget*>("cutsDock")->raise();
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts_slab_coronal.png")));
    side.azimuth_deg = 90;
    side.elevation_deg = 0;
    w.renderView()->setCamera(side);

    // Moving the crosshair moves the slab (its centre is the crosshair), still coronal.
    Vec3 p = w.crosshairPoint();
    p[1] += 15;
    w.setCrosshairPoint(p);
    EXPECT_EQ(w.cuts().slab->centre, w.crosshairPoint());
    EXPECT_EQ(*w.cuts().slab->normal, planeFrame(SliceAxis::Coronal).normal);
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(w.lastOutput()->cuts.slab->centre, w.crosshairPoint());

    // Back to the view direction: perpendicular to the side view, the whole profile shows.
    w.setSlabPlane(std::nullopt);
    EXPECT_FALSE(w.cuts().slab->normal);
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_GT(litColumns(), band * 2);
    w.close();
}

}  // namespace
