#include "app/viewer/preset_gallery.h"

#include "app/renderers.h"
#include "app/viewer/main_window_operators.h"

#include <QLabel>
#include <QListWidget>
#include <QPainter>
#include <QVBoxLayout>

namespace hdrvr::viewer {

namespace {
constexpr int kFileRole = Qt::UserRole + 1;
// The same pixmap in every mode: the style's tint of a selected icon would change what the
// thumbnail shows (the selection is the item's frame and label instead).
QIcon thumbnailIcon(const QImage& image) {
    QIcon icon;
    const QPixmap pm = QPixmap::fromImage(image);
    for (auto mode : {QIcon::Normal, QIcon::Selected, QIcon::Active}) icon.addPixmap(pm, mode);
    return icon;
}
}  // namespace

PresetGallery::PresetGallery(QWidget* parent)
    : QWidget(parent), controller_(std::make_unique<RenderController>(app::renderers().make(kCpuRaycasterName))) {
    setObjectName("presetGallery");
    list_ = new QListWidget;
    list_->setObjectName("presetGalleryList");
    list_->setViewMode(QListView::IconMode);
    list_->setIconSize(QSize(kThumbnailPixels, kThumbnailPixels));
    // Room under each thumbnail for two lines, the name, then operator · source, each as wide as the
    // grid (word wrap would wrap them at the thumbnail's width).
    list_->setGridSize(QSize(kThumbnailPixels + 64, kThumbnailPixels + 44));
    list_->setWordWrap(false);
    list_->setTextElideMode(Qt::ElideMiddle);
    list_->setResizeMode(QListView::Adjust);
    list_->setMovement(QListView::Static);
    list_->setSelectionMode(QAbstractItemView::SingleSelection);
    list_->setSpacing(2);
    status_ = new QLabel;
    status_->setObjectName("presetGalleryStatus");
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->addWidget(list_, 1);
    layout->addWidget(status_);
    connect(list_, &QListWidget::itemClicked, this, [this](QListWidgetItem* item) {
        emit presetChosen(item->data(kFileRole).toString());
    });
    connect(controller_.get(), &RenderController::finished, this, &PresetGallery::onFinished);
    connect(controller_.get(), &RenderController::failed, this, &PresetGallery::onFailed);
}

PresetGallery::~PresetGallery() { controller_->cancel(); }

QImage PresetGallery::placeholder(const QString& text) const {
    QImage img(kThumbnailPixels, kThumbnailPixels, QImage::Format_RGB32);
    img.fill(QColor(28, 30, 34));
    QPainter p(&img);
    p.setPen(QColor(150, 150, 150));
    p.drawRect(0, 0, kThumbnailPixels - 1, kThumbnailPixels - 1);
    p.drawText(img.rect(), Qt::AlignCenter | Qt::TextWordWrap, text);
    return img;
}

void PresetGallery::restart(std::vector<PresetEntry> presets, JobForPreset jobFor, GalleryTone tone) {
    controller_->cancel();
    const QString current = currentIndex() >= 0 ? QString::fromStdString(entry(currentIndex()).preset.name) : QString();
    entries_ = std::move(presets);
    jobFor_ = std::move(jobFor);
    tone_ = std::move(tone);
    thumbs_.assign(entries_.size(), Thumb{});
    next_ = 0;
    inFlight_ = -1;
    seconds_ = 0;
    list_->clear();
    const QIcon waiting = thumbnailIcon(placeholder(tr("rendering…")));
    for (const PresetEntry& e : entries_) {
        const QString source = e.source == "user" ? tr("your preset") : tr("built-in");
        // The operator by its short name (as `hdrvr presets list` gives it), so a label fits two lines.
        auto* item = new QListWidgetItem(waiting, tr("%1\n%2 · %3").arg(QString::fromStdString(e.preset.name),
                                                                        QString(toString(e.preset.op)), source));
        item->setToolTip(tr("%1 (%2)\n%3").arg(QString::fromStdString(e.preset.name), operatorTitle(e.preset.op),
                                               QString::fromStdString(e.preset.description)));
        item->setData(kFileRole, QString::fromStdString(e.file.string()));
        item->setTextAlignment(Qt::AlignHCenter | Qt::AlignTop);
        list_->addItem(item);
    }
    setCurrentPreset(current);
    submitNext();
}

void PresetGallery::cancel() {
    controller_->cancel();
    next_ = count();
    inFlight_ = -1;
}

void PresetGallery::submitNext() {
    inFlight_ = -1;
    if (next_ >= count() || !jobFor_) {
        status_->setText(tr("%1 presets · rendered in %2 s (CPU renderer, %3 px)")
                             .arg(count()).arg(seconds_, 0, 'f', 1).arg(kThumbnailPixels));
        if (next_ >= count() && count() > 0) emit allRendered();
        return;
    }
    inFlight_ = next_++;
    status_->setText(tr("Rendering %1 of %2…").arg(inFlight_ + 1).arg(count()));
    try {
        inFlightId_ = controller_->submit(jobFor_(entries_[size_t(inFlight_)].preset));
    } catch (const std::exception& e) {  // a preset that cannot make a job here (e.g. its operand)
        thumbs_[size_t(inFlight_)].error = QString::fromStdString(e.what());
        showThumb(inFlight_);
        submitNext();
    }
}

void PresetGallery::onFinished(std::shared_ptr<const RenderOutput> out) {
    if (inFlight_ < 0 || out->id != inFlightId_) return;  // a cancelled pass
    const int i = inFlight_;
    thumbs_[size_t(i)].output = out;
    seconds_ += out->seconds;
    showThumb(i);
    emit thumbnailRendered(i);
    submitNext();
}

void PresetGallery::onFailed(quint64 id, const QString& message) {
    if (inFlight_ < 0 || id != inFlightId_) return;
    thumbs_[size_t(inFlight_)].error = message;
    showThumb(inFlight_);
    submitNext();
}

void PresetGallery::showThumb(int i) {
    Thumb& t = thumbs_[size_t(i)];
    QListWidgetItem* item = list_->item(i);
    if (!t.error.isEmpty()) {
        item->setIcon(thumbnailIcon(placeholder(tr("not available on this study"))));
        item->setToolTip(item->toolTip() + "\n\n" + t.error);
        return;
    }
    if (!t.output || !tone_.screen) return;
    const auto& r = t.output->result;
    t.image = previewImage(r.luminance, r.a_star, r.b_star, *tone_.screen, tone_.toneMap, tone_.exposureStops);
    item->setIcon(thumbnailIcon(t.image));
}

void PresetGallery::setTone(GalleryTone tone) {
    tone_ = std::move(tone);
    for (int i = 0; i < count(); ++i)
        if (thumbs_[size_t(i)].output) showThumb(i);
}

void PresetGallery::setCurrentPreset(const QString& name) {
    list_->clearSelection();
    for (int i = 0; i < count(); ++i)
        if (!name.isEmpty() && QString::fromStdString(entries_[size_t(i)].preset.name) == name) {
            list_->setCurrentRow(i);
            list_->item(i)->setSelected(true);
            return;
        }
}

int PresetGallery::currentIndex() const {
    const auto sel = list_->selectedItems();
    return sel.isEmpty() ? -1 : list_->row(sel.front());
}

int PresetGallery::renderedCount() const {
    int n = 0;
    for (const Thumb& t : thumbs_) n += t.output != nullptr;
    return n;
}

}  // namespace hdrvr::viewer
