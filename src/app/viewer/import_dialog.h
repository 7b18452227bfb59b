#pragma once
// Import: pick a folder, DICOMDIR or file (or drop one on the main window), browse the series found
// (modality, description, dims, spacing, slice count, the importer's warnings), load one. Scanning and
// loading run off the GUI thread with a progress bar and Cancel; any failure is shown, never fatal.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "app/viewer/volume_import.h"
#include <atomic>
#include <memory>
#endif

#include <QDialog>
#include <QFutureWatcher>


class QLineEdit;
class QTableWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QLabel;

namespace hdrvr::viewer {

class ImportDialog : public QDialog {
    Q_OBJECT
public:
    explicit ImportDialog(QWidget* parent = nullptr);
    ~ImportDialog() override;

    void scan(const QString& path);  // starts scanning (asynchronously)
    void load(int row);              // starts loading a row of the browser
    void cancel();
    bool busy() const;
    const ScanResult* scanResult() const { return scan_.get(); }
    QTableWidget* table() const { return table_; }
    QString lastError() const { return lastError_; }

signals:
    void scanned(int seriesCount);
    // A series starts loading (the main window marks its views stale).
    void loadStarted(const QString& label);
    void loaded(std::shared_ptr<const hdrvr::viewer::LoadedSeries> series);
    void failed(QString message);

private:
    void setBusy(bool busy, const QString& what);
    void showSeries();
    void showDetails();
    void reportProgress(double f, const QString& stage);

    QLineEdit* path_;
    QTableWidget* table_;
    QPlainTextEdit* details_;
    QProgressBar* progress_;
    QPushButton *scanButton_, *loadButton_, *cancelButton_;
    QLabel* status_;
    std::shared_ptr<const ScanResult> scan_;
    std::shared_ptr<std::atomic<bool>> cancel_ = std::make_shared<std::atomic<bool>>(false);
    QFutureWatcher<void> watcher_;
    QString lastError_;
};

}  // namespace hdrvr::viewer
