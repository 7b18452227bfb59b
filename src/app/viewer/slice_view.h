#pragma once
// An axial, coronal or sagittal slice of the volume, resampled in patient space by the library
// (render/mpr.h: the same planes, labels and window as `hdrvr slices`), with the orientation letters
// at the four edges and window/level in HU for HU data, stored units otherwise. Square pixels in mm.
//
// Linked MPR: the view draws the reference lines of the other two planes through the shared patient
// point (crosshair(), in planeColour: axial red, sagittal yellow, coronal green, as 3D Slicer); a left
// click or drag asks for the point to move there (pointPicked; MainWindow moves the other planes).
// The wheel or Page Up/Down steps one slice along the normal, with Shift ten; Ctrl+wheel zooms about
// the cursor, middle or Shift+left drag pans, right drag sets window/level. Under the cursor: the
// patient position (mm, LPS) and the value (HU where the data are HU). The corner shows the slice's
// position along its normal and its spacing in mm.
//
// Measurements (render/slice_measure.h, the code `hdrvr measure` uses): with the distance tool a left
// drag measures between its ends, with the ellipse tool a left drag from the centre sets the semi-axes
// (an ellipse aligned with the image axes); each is kept in patient space, drawn with its values while
// its plane is shown, and cleared with a new study.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "render/cuts.h"
#include "render/mpr.h"
#include "render/slice_measure.h"
#include "core/volume.h"
#include <memory>
#include <optional>
#include <vector>
#endif

#include <QImage>
#include <QWidget>

class QPainter;


namespace hdrvr::viewer {

using SliceAxis = hdrvr::SlicePlane;
using WindowLevel = hdrvr::SliceWindow;

// The slice through the volume's centre moved to stack position `index` (clamped), as an 8-bit grey
// image at the volume's finest spacing (render/mpr.h windowSlice); `geometry` receives its geometry.
QImage sliceImage(const Volume& v, SliceAxis axis, int index, WindowLevel wl,
                  SliceConvention convention = SliceConvention::Radiological, SliceGeometry* geometry = nullptr);
int sliceCount(const Volume& v, SliceAxis axis);

enum class SliceTool { Navigate, Distance, Ellipse };

// One measurement made on a slice view, in patient space.
struct SliceMeasurement {
    SliceTool kind = SliceTool::Distance;  // Distance or Ellipse
    SliceAxis plane = SliceAxis::Axial;
    Vec3 a{}, b{};            // distance: the ends; ellipse: the centre and a corner of its box
    double distance_mm = 0;   // distance
    EllipseRoi roi;           // ellipse
    RoiStats stats;           // ellipse
    // One line for the measurements panel and the saved report, e.g. "axial · distance 57.3 mm".
    QString text(const QString& unit) const;
};

class SliceView : public QWidget {
    Q_OBJECT
public:
    SliceView(SliceAxis axis, QWidget* parent = nullptr);
    void setVolume(std::shared_ptr<const Volume> v);
    // Marks the view stale (a new study is loading): the image is cleared and a note shown until
    // setVolume.
    void setStale(const QString& note);
    bool stale() const { return stale_; }
    void setWindowLevel(WindowLevel wl);
    WindowLevel windowLevel() const { return wl_; }
    void setConvention(SliceConvention c);
    void setSlice(int index);
    int slice() const { return index_; }
    SliceAxis axis() const { return axis_; }
    const QImage& image() const { return image_; }
    const SliceGeometry& geometry() const { return geometry_; }
    // The letters drawn at the edges (empty without a volume).
    EdgeLabels labels() const { return image_.isNull() ? EdgeLabels{} : geometry_.labels; }
    QString valueUnit() const;
    // Where the image is drawn in the widget (aspect kept: square pixels in mm), zoom and pan applied.
    QRectF imageRect() const;

    // Linked MPR: the shared patient point whose other two planes this view draws.
    void setCrosshair(const Vec3& p);
    // The crop box (render/cuts.h) whose extent is drawn on this view's plane, where it crosses the box.
    void setCropBox(const std::optional<CropBox>& box);
    Vec3 crosshair() const { return crosshair_; }
    // Widget position of a patient point projected onto this plane, and the patient point (on this
    // slice) under a widget position.
    QPointF widgetPoint(const Vec3& p) const;
    Vec3 patientPoint(const QPointF& widget) const;
    // The cursor readout (position in mm and value), empty when the cursor is off the image.
    QString readout() const { return readout_; }
    // "S 12.5 mm · 2.5 mm slice": the slice's position along its normal and the stack's spacing.
    QString slicePositionText() const;

    // 2D zoom (1 = the whole plane fits) and pan (widget pixels).
    void setZoom(double zoom);
    double zoom() const { return zoom_; }
    QPointF pan() const { return pan_; }

    void setTool(SliceTool t) { tool_ = t; }
    SliceTool tool() const { return tool_; }
    const std::vector<SliceMeasurement>& measurements() const { return measurements_; }
    void clearMeasurements();
    // Adds a measurement made on this view's current slice (what the tools do on release). Returns
    // false (nothing added) for a zero-length distance, an empty ellipse or one outside the volume.
    bool addDistance(const Vec3& a, const Vec3& b);
    bool addEllipse(const Vec3& centre, const Vec3& corner);

signals:
    void sliceChanged(int index);
    // Right drag changes window (horizontal) and level (vertical), like most workstations.
    void windowLevelDragged(hdrvr::SliceWindow wl);
    // A left click or drag with the navigate tool: the shared point should move to `p` (LPS, mm).
    void pointPicked(hdrvr::Vec3 p);
    void measurementsChanged();

protected:
    void paintEvent(QPaintEvent*) override;
    void wheelEvent(QWheelEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;
    void mouseReleaseEvent(QMouseEvent*) override;
    void leaveEvent(QEvent*) override;

private:
    void refresh(bool resample = true);
    QRectF viewport() const;  // the widget less the margins for the letters
    QRectF fitRect() const;   // the image at zoom 1: centred in the viewport, aspect kept
    QRectF shownRect() const; // the part of imageRect() inside the viewport
    void updateReadout(const QPointF& widget);
    bool onSlice(const Vec3& p) const;  // within half a slice of the plane shown
    // The outline (labels false, clipped to the image) or the values beside it (labels true).
    void paintMeasurement(QPainter& p, const SliceMeasurement& m, bool pending, bool labels) const;
    SliceAxis axis_;
    std::shared_ptr<const Volume> volume_;
    WindowLevel wl_;
    SliceConvention convention_ = SliceConvention::Radiological;
    int index_ = 0;
    bool stale_ = false;
    QString staleNote_;
    QImage image_;
    SliceImage slice_;  // the resampled plane, re-windowed on window/level changes
    SliceGeometry geometry_;
    QPointF last_;
    Vec3 crosshair_{};
    std::optional<CropBox> cropBox_;
    double zoom_ = 1;
    QPointF pan_;
    QString readout_;
    SliceTool tool_ = SliceTool::Navigate;
    std::vector<SliceMeasurement> measurements_;
    std::optional<SliceMeasurement> pending_;  // the measurement being dragged
    enum class Drag { None, Point, Pan, Window, Measure } drag_ = Drag::None;
};

}  // namespace hdrvr::viewer
