#pragma once
// Presets → Gallery…: one thumbnail per preset (the user's own and the built-in ones), each rendered on
// the open study with the CPU renderer and shown as the main image is (the display's luminance tone
// mapped to the preview screen), so a thumbnail is what a click on it gives. The thumbnails render one
// after another on the gallery's own RenderController (the main view's renders are never cancelled by
// it), appear as they finish (a placeholder until then), and a restart (new study, new display)
// cancels the pass in flight. A click emits presetChosen; the main window applies the preset as the
// Presets menu does (undoable).
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "app/viewer/display_image.h"
#include "app/viewer/render_controller.h"
#include "render/io/preset_json.h"
#include <functional>
#include <memory>
#include <vector>
#endif

#include <QImage>
#include <QWidget>

class QListWidget;
class QLabel;

namespace hdrvr::viewer {

// How a thumbnail is shown: the main image's preview screen, tone map and exposure (display_image.h).
struct GalleryTone {
    std::shared_ptr<const DisplayProfile> screen;
    ToneMap toneMap = ToneMap::LogLinear;
    double exposureStops = 0;
};

class PresetGallery : public QWidget {
    Q_OBJECT
public:
    // The side of a thumbnail (square), px: large enough to tell bone from skin, small enough that the
    // whole gallery renders in a few seconds on two cores and two columns fit beside the views.
    static constexpr int kThumbnailPixels = 128;
    // The render of one preset's thumbnail on the open study at kThumbnailPixels.
    using JobForPreset = std::function<RenderJob(const Preset&)>;

    explicit PresetGallery(QWidget* parent = nullptr);
    ~PresetGallery() override;

    // Lists `presets` (placeholders) and starts rendering their thumbnails with `jobFor`, cancelling a
    // pass in flight.
    void restart(std::vector<PresetEntry> presets, JobForPreset jobFor, GalleryTone tone);
    // Cancels the pass in flight; the thumbnails rendered so far stay.
    void cancel();
    // Tone maps the rendered thumbnails anew (a new preview screen, tone map or exposure: the
    // luminance is the same, nothing is rendered again).
    void setTone(GalleryTone tone);
    // Highlights the preset of that name (none for "").
    void setCurrentPreset(const QString& name);

    int count() const { return int(entries_.size()); }
    int renderedCount() const;
    bool rendering() const { return inFlight_ >= 0 || next_ < count(); }
    const PresetEntry& entry(int i) const { return entries_[size_t(i)]; }
    // The thumbnail as shown (null until rendered) and the luminance it was made from.
    QImage thumbnail(int i) const { return thumbs_[size_t(i)].image; }
    std::shared_ptr<const RenderOutput> rendered(int i) const { return thumbs_[size_t(i)].output; }
    QString failure(int i) const { return thumbs_[size_t(i)].error; }
    int currentIndex() const;
    QListWidget* list() const { return list_; }
    // The worker's seconds for the thumbnails of this pass (render and bind, summed).
    double renderSeconds() const { return seconds_; }

signals:
    void presetChosen(QString file);
    void thumbnailRendered(int index);
    void allRendered();

private:
    struct Thumb {
        std::shared_ptr<const RenderOutput> output;
        QImage image;
        QString error;
    };
    void submitNext();
    void onFinished(std::shared_ptr<const RenderOutput> out);
    void onFailed(quint64 id, const QString& message);
    void showThumb(int i);
    QImage placeholder(const QString& text) const;

    std::unique_ptr<RenderController> controller_;
    std::vector<PresetEntry> entries_;
    std::vector<Thumb> thumbs_;
    JobForPreset jobFor_;
    GalleryTone tone_;
    int next_ = 0;            // the next preset to submit
    int inFlight_ = -1;       // the preset being rendered
    quint64 inFlightId_ = 0;  // its job id
    double seconds_ = 0;
    QListWidget* list_ = nullptr;
    QLabel* status_ = nullptr;
};

}  // namespace hdrvr::viewer
