#pragma once
// File → Query/Retrieve…: pick an archive node (pacs.json, as `hdrvr pacs nodes` lists them),
// search it (patient ID and name, study date range, modality, accession, description), browse the
// studies found with their series beneath (patient columns only when "Show patient details" is
// ticked; the search lists studies only, and each shown page's series are listed in the background,
// so page 1 of a large answer comes without a series search per study), page through a large answer, and retrieve a series or a whole study into the local study
// cache (dicom/net/study_cache.h) with progress and Cancel. A retrieve that is cancelled or fails
// keeps the instances already complete and the next one fetches only the rest. The search and the
// retrieve run off the GUI thread; the dialog talks to the node through dicom/net/archive_client.h
// only. When a retrieve completes the dialog emits `retrieved` with the folder, which the main
// window opens in the series browser.
// moc (Qt 6.4) cannot parse the C++20 standard headers: it sees only the Qt includes.
#ifndef Q_MOC_RUN
#include "dicom/net/archive_client.h"
#include "dicom/net/study_cache.h"
#include <atomic>
#include <memory>
#include <optional>
#endif

#include <QDialog>
#include <QFutureWatcher>

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTreeWidget;

namespace hdrvr::viewer {

// The configured nodes into `box` (name, AE@HOST:PORT or URL as tooltip). Returns the configuration,
// or the error text in `error` (empty on success) when pacs.json cannot be read.
dicom::net::PacsConfig loadNodesInto(QComboBox* box, QString& error);
// `label` shows the warning of the node chosen in `box` (dicom::net::plainHttpCredentialsWarning),
// hidden when it has none; follows the box's choice and reloads.
void showNodeWarnings(QComboBox* box, QLabel* label);

// The columns of the study table.
enum class StudyColumn { Date, Description, Modalities, Accession, Instances, PatientName, PatientId, Uid, Count };

class QueryRetrieveDialog : public QDialog {
    Q_OBJECT
public:
    explicit QueryRetrieveDialog(QWidget* parent = nullptr);
    ~QueryRetrieveDialog() override;

    void reloadNodes();          // reads pacs.json again
    void search();               // starts the C-FIND with the form's keys
    // Retrieves the selected series (a series row) or study (a study row) into the cache.
    void retrieveSelected();
    void cancel();
    bool busy() const;

    void setMaxStudies(std::size_t n) { maxStudies_ = n; }  // the C-FIND's bound (default 500)
    void setPageSize(int n);                                 // studies per page (default 25)
    void showPage(int page);
    int page() const { return page_; }
    int pageCount() const;

    // Also told every progress report of a retrieve, on the retrieve's thread; returning false
    // cancels as Cancel does (a caller that wants to stop at a given instance count: the benchmark,
    // the tests).
    void setRetrieveObserver(ProgressCallback observer) { observer_ = std::move(observer); }

    // The study the main window shows: never evicted.
    void setOpenStudy(const std::string& uid) { openStudy_ = uid; }

    QTreeWidget* tree() const { return tree_; }
    QComboBox* nodeBox() const { return nodeBox_; }
    QLabel* nodeWarning() const { return nodeWarning_; }
    QCheckBox* showPatientDetails() const { return showPhi_; }
    QLineEdit* field(const char* name) const;  // "patient_id", "patient_name", "date_from", "date_to", "accession", "description"
    QComboBox* modalityBox() const { return modality_; }
    QProgressBar* progressBar() const { return progress_; }
    QString statusText() const;
    QString lastError() const { return lastError_; }
    const dicom::net::StudyCache* cache() const { return cache_.get(); }
    std::size_t studyCount() const { return found_ ? found_->studies.size() : 0; }
    // Whether the series of the shown page's studies are still being fetched (in the background:
    // a search lists the studies only, each page's series come once it is shown).
    bool seriesPending() const { return seriesFetching_; }

signals:
    void searched(int studies);
    void retrieved(QString folder, QString studyUid);
    void failed(QString message);

private:
    std::optional<dicom::net::StudyQuery> formQuery();
    std::unique_ptr<dicom::net::ArchiveClient> client(QString& error) const;
    void setBusy(bool b, const QString& what);
    void showStatus(const QString& text, bool error = false);
    void refreshPhiColumns();
    void updateButtons();

    QComboBox* nodeBox_;
    QLineEdit *patientId_, *patientName_, *dateFrom_, *dateTo_, *accession_, *description_;
    QComboBox* modality_;
    QCheckBox* showPhi_;
    QTreeWidget* tree_;
    QLabel *pageLabel_, *status_, *nodeWarning_;
    QPushButton *searchButton_, *prevButton_, *nextButton_, *retrieveButton_, *cancelButton_;
    QProgressBar* progress_;

    dicom::net::PacsConfig config_;
    std::unique_ptr<dicom::net::StudyCache> cache_;
    void fetchSeriesOfPage();

    std::shared_ptr<dicom::net::FindResult> found_;  // changed on the GUI thread only
    std::vector<char> seriesLoaded_;                  // by study of found_
    std::shared_ptr<dicom::net::ArchiveClient> foundClient_;
    QFutureWatcher<void> seriesWatcher_;
    bool seriesFetching_ = false;  // until its result is in, on the GUI thread
    std::string foundNode_;
    std::size_t maxStudies_ = 500;
    int pageSize_ = 25, page_ = 0;
    std::string openStudy_, retrieving_;
    ProgressCallback observer_;
    std::shared_ptr<std::atomic<bool>> cancel_ = std::make_shared<std::atomic<bool>>(false);
    QFutureWatcher<void> watcher_;
    QString lastError_;
};

}  // namespace hdrvr::viewer
