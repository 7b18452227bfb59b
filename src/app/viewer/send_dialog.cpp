#include "app/viewer/send_dialog.h"

#include "app/viewer/query_retrieve_dialog.h"
#include "core/output_set.h"
#include "dicom/net/archive_client.h"

#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QImage>
#include <QPixmap>
#include <QLabel>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include <filesystem>

namespace hdrvr::viewer {
namespace net = dicom::net;

SendDialog::SendDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Send to PACS"));
    resize(560, 340);
    auto* v = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    nodeBox_ = new QComboBox;
    form->addRow(tr("Archive:"), nodeBox_);
    nodeWarning_ = new QLabel;
    showNodeWarnings(nodeBox_, nodeWarning_);
    form->addRow(QString(), nodeWarning_);
    what_ = new QLabel;
    what_->setWordWrap(true);
    form->addRow(tr("Sends:"), what_);
    thumbnail_ = new QLabel;
    thumbnail_->setFixedSize(160, 160);
    thumbnail_->setAlignment(Qt::AlignCenter);
    thumbnail_->setStyleSheet("background: black;");
    form->addRow(QString(), thumbnail_);
    v->addLayout(form);
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setVisible(false);
    v->addWidget(progress_);
    status_ = new QLabel;
    status_->setWordWrap(true);
    status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    v->addWidget(status_, 1);
    auto* buttons = new QHBoxLayout;
    buttons->addStretch(1);
    sendButton_ = new QPushButton(tr("Send"));
    sendButton_->setDefault(true);
    auto* close = new QPushButton(tr("Close"));
    buttons->addWidget(sendButton_);
    buttons->addWidget(close);
    v->addLayout(buttons);
    connect(sendButton_, &QPushButton::clicked, this, &SendDialog::send);
    connect(close, &QPushButton::clicked, this, &QDialog::reject);
    reloadNodes();
}

SendDialog::~SendDialog() { watcher_.waitForFinished(); }

bool SendDialog::busy() const { return watcher_.isRunning(); }

QString SendDialog::statusText() const { return status_->text(); }

void SendDialog::showStatus(const QString& text, bool error) {
    status_->setText(text);
    status_->setStyleSheet(error ? "color: #e06c60;" : "");
    if (error) lastError_ = text;
}

void SendDialog::reloadNodes() {
    QString error;
    config_ = loadNodesInto(nodeBox_, error);
    if (!error.isEmpty()) showStatus(error, true);
}

void SendDialog::setCapture(dicom::SecondaryCaptureInput capture) {
    what_->setText(tr("the rendering as shown (%1 × %2, 8-bit RGB) as a Secondary Capture in the open study, new series “%3”")
                       .arg(capture.width)
                       .arg(capture.height)
                       .arg(QString::fromStdString(dicom::secondaryCaptureSeriesDescription(capture.parameters))));
    const QImage image(capture.rgb.data(), capture.width, capture.height, capture.width * 3, QImage::Format_RGB888);
    thumbnail_->setPixmap(QPixmap::fromImage(image.scaled(thumbnail_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation)));
    capture_ = std::make_shared<const dicom::SecondaryCaptureInput>(std::move(capture));
    sendButton_->setEnabled(true);
}

void SendDialog::send() {
    if (busy() || !capture_) return;
    const std::string name = nodeBox_->currentText().toStdString();
    if (name.empty()) return showStatus(tr("No archive node chosen (none configured in pacs.json?)"), true);
    std::shared_ptr<net::ArchiveClient> client;
    try {
        client = net::makeArchiveClient(net::resolveNode(config_, name), config_);
    } catch (const std::exception& e) {
        showStatus(QString::fromStdString(e.what()), true);
        emit failed(lastError_);
        return;
    }
    const QString node = QString::fromStdString(name);
    progress_->setVisible(true);
    progress_->setValue(0);
    progress_->setFormat(tr("writing %p%"));
    sendButton_->setEnabled(false);
    showStatus(tr("Sending to %1…").arg(node));
    auto capture = capture_;
    QPointer<SendDialog> self(this);
    watcher_.setFuture(QtConcurrent::run([self, client, capture, node] {
        QString error, series;
        // The file lives only while it is sent: under the system's temporary folder, removed after.
        const std::filesystem::path file =
            uniqueTemporarySibling(std::filesystem::temp_directory_path() / "hdrvr-secondary-capture.dcm");
        try {
            const dicom::SecondaryCaptureUids uids = dicom::writeSecondaryCapture(*capture, file);
            series = QString::fromStdString(uids.seriesInstanceUid);
            const net::SendResult r = client->send({file}, [self](const ProgressReport& p) {
                const double f = p.fraction;
                QMetaObject::invokeMethod(self, [self, f] {
                    if (!self) return;
                    self->progress_->setValue(int(f * 1000));
                    self->progress_->setFormat(QObject::tr("sending %p%"));
                });
                return true;
            });
            if (r.failed > 0 || r.sent == 0)
                error = QObject::tr("%1 refused the capture: %2")
                            .arg(node, QString::fromStdString(r.failures.empty() ? std::string("no reason given") : r.failures.front()));
        } catch (const std::exception& e) {
            error = QObject::tr("Send to %1 failed: %2").arg(node, QString::fromStdString(e.what()));
        }
        std::error_code ec;
        std::filesystem::remove(file, ec);
        QMetaObject::invokeMethod(self, [self, error, node, series] {
            if (!self) return;
            self->progress_->setVisible(false);
            self->sendButton_->setEnabled(true);
            if (!error.isEmpty()) {
                self->showStatus(error, true);
                emit self->failed(error);
                return;
            }
            self->showStatus(self->tr("Sent to %1: a new series in the open study").arg(node));
            emit self->sent(node, series);
        });
    }));
}

}  // namespace hdrvr::viewer
