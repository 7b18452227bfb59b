#pragma once
// An orthogonal slice of the volume (axial, coronal or sagittal in voxel axes: k, j or i fixed) with
// window/level in HU; pixels are drawn with the voxel spacing's aspect ratio, superior up in the
// coronal and sagittal views. The wheel (or Page Up/Down) moves through the slices.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "render/volume.h"
#include <memory>
#endif

#include <QImage>
#include <QWidget>


namespace hdrvr::viewer {

enum class SliceAxis { Axial, Coronal, Sagittal };
const char* toString(SliceAxis a);

struct WindowLevel {
    double window = 400;  // HU
    double level = 40;    // HU
};

// The slice as an 8-bit grey image (no aspect correction): grey = clamp((HU − (L − W/2)) / W) · 255.
QImage sliceImage(const Volume& v, SliceAxis axis, int index, WindowLevel wl);
int sliceCount(const Volume& v, SliceAxis axis);
// Physical size (mm) of the slice image's pixels along x and y.
std::pair<double, double> slicePixelMm(const Volume& v, SliceAxis axis);

class SliceView : public QWidget {
    Q_OBJECT
public:
    SliceView(SliceAxis axis, QWidget* parent = nullptr);
    void setVolume(std::shared_ptr<const Volume> v);
    void setWindowLevel(WindowLevel wl);
    WindowLevel windowLevel() const { return wl_; }
    void setSlice(int index);
    int slice() const { return index_; }
    SliceAxis axis() const { return axis_; }
    const QImage& image() const { return image_; }

signals:
    void sliceChanged(int index);
    // Right drag changes window (horizontal) and level (vertical), like most workstations.
    void windowLevelDragged(hdrvr::viewer::WindowLevel wl);

protected:
    void paintEvent(QPaintEvent*) override;
    void wheelEvent(QWheelEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;

private:
    void refresh();
    SliceAxis axis_;
    std::shared_ptr<const Volume> volume_;
    WindowLevel wl_;
    int index_ = 0;
    QImage image_;
    QPointF last_;
};

}  // namespace hdrvr::viewer
