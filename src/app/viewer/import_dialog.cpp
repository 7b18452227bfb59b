#include "app/viewer/import_dialog.h"

#include "core/error.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

namespace hdrvr::viewer {

ImportDialog::ImportDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Import DICOM"));
    resize(900, 520);
    auto* v = new QVBoxLayout(this);
    auto* row = new QHBoxLayout;
    path_ = new QLineEdit;
    path_->setPlaceholderText(tr("Folder, DICOMDIR, file, or FILE:WxHxD:TYPE"));
    auto* folder = new QPushButton(tr("Folder…"));
    auto* file = new QPushButton(tr("DICOMDIR / file…"));
    scanButton_ = new QPushButton(tr("Scan"));
    row->addWidget(path_, 1);
    row->addWidget(folder);
    row->addWidget(file);
    row->addWidget(scanButton_);
    v->addLayout(row);

    table_ = new QTableWidget(0, 8);
    table_->setHorizontalHeaderLabels({tr("Series"), tr("Kind"), tr("Modality"), tr("Description"), tr("Dims"),
                                       tr("Spacing (mm)"), tr("Slices"), tr("Warnings")});
    table_->horizontalHeader()->setSectionResizeMode(3, QHeaderView::Stretch);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->verticalHeader()->hide();
    v->addWidget(table_, 3);
    details_ = new QPlainTextEdit;
    details_->setReadOnly(true);
    details_->setPlaceholderText(tr("Warnings and skipped files"));
    v->addWidget(details_, 1);

    auto* bottom = new QHBoxLayout;
    status_ = new QLabel;
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setVisible(false);
    cancelButton_ = new QPushButton(tr("Cancel"));
    cancelButton_->setEnabled(false);
    loadButton_ = new QPushButton(tr("Load"));
    loadButton_->setDefault(true);
    loadButton_->setEnabled(false);
    auto* close = new QPushButton(tr("Close"));
    bottom->addWidget(status_, 1);
    bottom->addWidget(progress_, 1);
    bottom->addWidget(cancelButton_);
    bottom->addWidget(loadButton_);
    bottom->addWidget(close);
    v->addLayout(bottom);

    connect(folder, &QPushButton::clicked, this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Open DICOM folder"), path_->text());
        if (!d.isEmpty()) scan(d);
    });
    connect(file, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, tr("Open DICOMDIR or DICOM file"), path_->text());
        if (!f.isEmpty()) scan(f);
    });
    connect(scanButton_, &QPushButton::clicked, this, [this] { scan(path_->text()); });
    connect(loadButton_, &QPushButton::clicked, this, [this] { load(table_->currentRow()); });
    connect(cancelButton_, &QPushButton::clicked, this, &ImportDialog::cancel);
    connect(close, &QPushButton::clicked, this, [this] {
        cancel();
        reject();
    });
    connect(table_, &QTableWidget::itemSelectionChanged, this, &ImportDialog::showDetails);
    connect(table_, &QTableWidget::cellDoubleClicked, this, [this](int r, int) { load(r); });
}

ImportDialog::~ImportDialog() {
    cancel();
    watcher_.waitForFinished();
}

bool ImportDialog::busy() const { return watcher_.isRunning(); }

void ImportDialog::cancel() { cancel_->store(true); }

void ImportDialog::setBusy(bool b, const QString& what) {
    progress_->setVisible(b);
    progress_->setValue(0);
    cancelButton_->setEnabled(b);
    scanButton_->setEnabled(!b);
    loadButton_->setEnabled(!b && table_->currentRow() >= 0);
    status_->setText(what);
}

void ImportDialog::reportProgress(double f, const QString& stage) {
    progress_->setValue(int(f * 1000));
    progress_->setFormat(stage + " %p%");
}

void ImportDialog::scan(const QString& path) {
    if (busy() || path.isEmpty()) return;
    path_->setText(path);
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    setBusy(true, tr("Scanning…"));
    auto cancelFlag = cancel_;
    const std::filesystem::path p = path.toStdString();
    QPointer<ImportDialog> self(this);
    watcher_.setFuture(QtConcurrent::run([self, p, cancelFlag] {
        std::shared_ptr<const ScanResult> result;
        QString error;
        try {
            result = std::make_shared<ScanResult>(scanForSeries(p, [self, cancelFlag](double f, std::string_view s) {
                const QString stage = QString::fromUtf8(s.data(), int(s.size()));
                QMetaObject::invokeMethod(self, [self, f, stage] { if (self) self->reportProgress(f, stage); });
                return !cancelFlag->load();
            }));
        } catch (const Cancelled&) {
            error = tr("Scan cancelled");
        } catch (const std::exception& e) {
            error = QString::fromStdString(e.what());
        } catch (...) {
            error = tr("scan failed for an unknown reason");
        }
        QMetaObject::invokeMethod(self, [self, result, error] {
            if (!self) return;
            self->setBusy(false, error.isEmpty() ? self->tr("%1 series").arg(result->series.size()) : error);
            if (!error.isEmpty()) {
                self->lastError_ = error;
                emit self->failed(error);
                return;
            }
            self->scan_ = result;
            self->showSeries();
            emit self->scanned(int(result->series.size()));
        });
    }));
}

void ImportDialog::showSeries() {
    table_->setRowCount(0);
    if (!scan_) return;
    int preferred = -1;
    for (const auto& s : scan_->series) {
        const int r = table_->rowCount();
        table_->insertRow(r);
        const QStringList cells{
            QString::fromStdString(s.label), QString::fromStdString(s.kind), QString::fromStdString(s.modality),
            QString::fromStdString(s.description),
            QString("%1 × %2 × %3").arg(s.dims[0]).arg(s.dims[1]).arg(s.dims[2]),
            QString("%1 × %2 × %3").arg(s.spacing_mm[0], 0, 'g', 4).arg(s.spacing_mm[1], 0, 'g', 4).arg(s.spacing_mm[2], 0, 'g', 4),
            QString::number(s.slices), QString::number(s.warnings.size())};
        for (int c = 0; c < cells.size(); ++c) table_->setItem(r, c, new QTableWidgetItem(cells[c]));
        if (preferred < 0 && (s.kind == "volume" || s.kind == "raw")) preferred = r;
    }
    table_->resizeColumnsToContents();
    if (table_->rowCount() > 0) table_->selectRow(preferred >= 0 ? preferred : 0);
    status_->setText(tr("%1 series · %2 files seen · %3 skipped")
                         .arg(scan_->series.size()).arg(scan_->filesSeen).arg(scan_->skippedFiles));
    loadButton_->setEnabled(table_->rowCount() > 0);
    showDetails();
}

void ImportDialog::showDetails() {
    QStringList lines;
    if (!scan_) return;
    const int r = table_->currentRow();
    if (r >= 0 && r < int(scan_->series.size()))
        for (const auto& w : scan_->series[r].warnings) lines << QString::fromStdString("warning: " + w);
    for (const auto& w : scan_->warnings) lines << QString::fromStdString("scan: " + w);
    for (const auto& s : scan_->skipped) lines << QString::fromStdString("skipped: " + s);
    details_->setPlainText(lines.join('\n'));
    loadButton_->setEnabled(!busy() && r >= 0);
}

void ImportDialog::load(int row) {
    if (busy() || !scan_ || row < 0 || row >= int(scan_->series.size())) return;
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    setBusy(true, tr("Loading %1…").arg(QString::fromStdString(scan_->series[row].label)));
    emit loadStarted(QString::fromStdString(scan_->series[row].label));
    auto cancelFlag = cancel_;
    auto scan = scan_;
    QPointer<ImportDialog> self(this);
    watcher_.setFuture(QtConcurrent::run([self, scan, row, cancelFlag] {
        std::shared_ptr<const LoadedSeries> result;
        QString error;
        try {
            result = std::make_shared<LoadedSeries>(loadScannedSeries(*scan, row, [self, cancelFlag](double f, std::string_view s) {
                const QString stage = QString::fromUtf8(s.data(), int(s.size()));
                QMetaObject::invokeMethod(self, [self, f, stage] { if (self) self->reportProgress(f, stage); });
                return !cancelFlag->load();
            }));
        } catch (const Cancelled&) {
            error = tr("Loading cancelled");
        } catch (const std::exception& e) {
            error = QString::fromStdString(e.what());
        } catch (...) {
            error = tr("loading failed for an unknown reason");
        }
        QMetaObject::invokeMethod(self, [self, result, error] {
            if (!self) return;
            self->setBusy(false, error.isEmpty() ? self->tr("Loaded") : error);
            if (!error.isEmpty()) {
                self->lastError_ = error;
                emit self->failed(error);
                return;
            }
            emit self->loaded(result);
            self->accept();
        });
    }));
}

}  // namespace hdrvr::viewer
