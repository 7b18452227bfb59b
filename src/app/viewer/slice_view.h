#pragma once
// An axial, coronal or sagittal slice of the volume, resampled in patient space by the library
// (render/mpr.h: the same planes, labels and window as `hdrvr slices`), with the orientation letters
// at the four edges and window/level in HU for HU data, stored units otherwise. Square pixels in mm.
// The wheel (or Page Up/Down) moves through the slices along the plane's normal.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "render/mpr.h"
#include "render/volume.h"
#include <memory>
#endif

#include <QImage>
#include <QWidget>


namespace hdrvr::viewer {

using SliceAxis = hdrvr::SlicePlane;
using WindowLevel = hdrvr::SliceWindow;

// The slice through the volume's centre moved to stack position `index` (clamped), as an 8-bit grey
// image at the volume's finest spacing (render/mpr.h windowSlice); `geometry` receives its geometry.
QImage sliceImage(const Volume& v, SliceAxis axis, int index, WindowLevel wl,
                  SliceConvention convention = SliceConvention::Radiological, SliceGeometry* geometry = nullptr);
int sliceCount(const Volume& v, SliceAxis axis);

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
    // Where the image is drawn in the widget (aspect kept: square pixels in mm).
    QRectF imageRect() const;

signals:
    void sliceChanged(int index);
    // Right drag changes window (horizontal) and level (vertical), like most workstations.
    void windowLevelDragged(hdrvr::SliceWindow wl);

protected:
    void paintEvent(QPaintEvent*) override;
    void wheelEvent(QWheelEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;

private:
    void refresh(bool resample = true);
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
};

}  // namespace hdrvr::viewer
