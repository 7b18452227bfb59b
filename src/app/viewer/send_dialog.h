#pragma once
// File → Send to PACS…: the current rendering as a DICOM Secondary Capture (dicom/secondary_capture.h:
// the image as shown, in the open study, a new series named by the render parameters) sent to a
// configured archive node. Writing and sending run off the GUI thread with a progress bar; a failure
// names the node and what happened.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "dicom/net/pacs_config.h"
#include "dicom/secondary_capture.h"
#include <memory>
#endif

#include <QDialog>
#include <QFutureWatcher>

class QComboBox;
class QLabel;
class QProgressBar;
class QPushButton;

namespace hdrvr::viewer {

class SendDialog : public QDialog {
    Q_OBJECT
public:
    explicit SendDialog(QWidget* parent = nullptr);
    ~SendDialog() override;

    // What Send sends: the capture (its source instance, parameters and pixels).
    void setCapture(dicom::SecondaryCaptureInput capture);
    void reloadNodes();
    void send();  // starts writing and sending (asynchronously)
    bool busy() const;

    QComboBox* nodeBox() const { return nodeBox_; }
    QLabel* nodeWarning() const { return nodeWarning_; }
    QString statusText() const;
    QString lastError() const { return lastError_; }

signals:
    void sent(QString node, QString seriesInstanceUid);
    void failed(QString message);

private:
    void showStatus(const QString& text, bool error = false);

    QComboBox* nodeBox_;
    QLabel *what_, *thumbnail_, *status_, *nodeWarning_;
    QProgressBar* progress_;
    QPushButton* sendButton_;
    dicom::net::PacsConfig config_;
    std::shared_ptr<const dicom::SecondaryCaptureInput> capture_;
    QFutureWatcher<void> watcher_;
    QString lastError_;
};

}  // namespace hdrvr::viewer
