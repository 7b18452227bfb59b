#include "app/viewer/query_retrieve_dialog.h"

#include "app/resources.h"
#include "core/error.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpressionValidator>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {
namespace net = dicom::net;

namespace {

constexpr int kStudyRole = Qt::UserRole;       // index in FindResult::studies
constexpr int kSeriesRole = Qt::UserRole + 1;  // index in StudyMatch::series; -1 on a study row

int col(StudyColumn c) { return static_cast<int>(c); }

QString dicomDate(const std::string& d) {
    if (d.size() != 8) return QString::fromStdString(d);
    return QString::fromStdString(d.substr(0, 4) + "-" + d.substr(4, 2) + "-" + d.substr(6, 2));
}

QString count(const std::optional<int>& n) { return n ? QString::number(*n) : QString("?"); }

constexpr int kNodeWarningRole = Qt::UserRole + 1;  // a node's plainHttpCredentialsWarning

}  // namespace

void showNodeWarnings(QComboBox* box, QLabel* label) {
    label->setWordWrap(true);
    label->setStyleSheet("color: #e0a040;");
    label->setVisible(false);
    const auto update = [box, label] {
        const QString w = box->currentData(kNodeWarningRole).toString();
        label->setText(w.isEmpty() ? QString() : QObject::tr("Warning: %1").arg(w));
        label->setVisible(!w.isEmpty());
    };
    QObject::connect(box, &QComboBox::currentIndexChanged, label, update);
    // The first item added becomes current before its warning is set on it.
    QObject::connect(box->model(), &QAbstractItemModel::dataChanged, label, update);
}

net::PacsConfig loadNodesInto(QComboBox* box, QString& error) {
    box->clear();
    error.clear();
    net::PacsConfig config;
    try {
        config = net::loadPacsConfig(app::pacsConfigFiles());
    } catch (const std::exception& e) {
        error = QString::fromStdString(e.what());
        return config;
    }
    for (const auto& n : config.nodes) {
        box->addItem(QString::fromStdString(n.name));
        box->setItemData(box->count() - 1,
                         QString::fromStdString(n.isDimse() ? n.aeTitle + "@" + n.host + ":" + std::to_string(n.port) : n.url),
                         Qt::ToolTipRole);
        box->setItemData(box->count() - 1, QString::fromStdString(net::plainHttpCredentialsWarning(n)), kNodeWarningRole);
    }
    if (config.nodes.empty())
        error = QObject::tr("No archive nodes configured: add them to ~/.config/hdrvr/pacs.json or /etc/hdrvr/pacs.json "
                            "(hdrvr pacs nodes lists them)");
    return config;
}

QueryRetrieveDialog::QueryRetrieveDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Query/Retrieve"));
    resize(1000, 620);
    auto* v = new QVBoxLayout(this);

    auto* top = new QHBoxLayout;
    top->addWidget(new QLabel(tr("Archive:")));
    nodeBox_ = new QComboBox;
    nodeBox_->setMinimumWidth(200);
    top->addWidget(nodeBox_);
    top->addStretch(1);
    showPhi_ = new QCheckBox(tr("Show patient details"));
    showPhi_->setToolTip(tr("Patient name and ID are hidden unless you ask for them"));
    top->addWidget(showPhi_);
    v->addLayout(top);
    nodeWarning_ = new QLabel;
    showNodeWarnings(nodeBox_, nodeWarning_);
    v->addWidget(nodeWarning_);

    auto* form = new QGroupBox(tr("Search"));
    auto* g = new QGridLayout(form);
    const auto edit = [](const QString& placeholder) {
        auto* e = new QLineEdit;
        e->setPlaceholderText(placeholder);
        e->setClearButtonEnabled(true);
        return e;
    };
    patientId_ = edit(tr("any"));
    patientName_ = edit(tr("any (wildcards * ?)"));
    accession_ = edit(tr("any"));
    description_ = edit(tr("any (wildcards * ?)"));
    dateFrom_ = edit(tr("YYYYMMDD"));
    dateTo_ = edit(tr("YYYYMMDD"));
    auto* dateValidator = new QRegularExpressionValidator(QRegularExpression("[0-9]{0,8}"), this);
    dateFrom_->setValidator(dateValidator);
    dateTo_->setValidator(dateValidator);
    modality_ = new QComboBox;
    modality_->setEditable(true);
    modality_->addItems({"", "CT", "MR", "PT", "NM", "US", "XA", "CR", "DX", "MG", "OT"});
    auto* dates = new QHBoxLayout;
    dates->addWidget(dateFrom_);
    dates->addWidget(new QLabel(tr("to")));
    dates->addWidget(dateTo_);
    g->addWidget(new QLabel(tr("Patient ID")), 0, 0);
    g->addWidget(patientId_, 0, 1);
    g->addWidget(new QLabel(tr("Patient name")), 0, 2);
    g->addWidget(patientName_, 0, 3);
    g->addWidget(new QLabel(tr("Study date")), 0, 4);
    g->addLayout(dates, 0, 5);
    g->addWidget(new QLabel(tr("Modality")), 1, 0);
    g->addWidget(modality_, 1, 1);
    g->addWidget(new QLabel(tr("Accession")), 1, 2);
    g->addWidget(accession_, 1, 3);
    g->addWidget(new QLabel(tr("Description")), 1, 4);
    g->addWidget(description_, 1, 5);
    searchButton_ = new QPushButton(tr("Search"));
    searchButton_->setDefault(true);
    g->addWidget(searchButton_, 0, 6, 2, 1);
    g->setColumnStretch(3, 1);
    g->setColumnStretch(5, 1);
    v->addWidget(form);

    tree_ = new QTreeWidget;
    tree_->setColumnCount(col(StudyColumn::Count));
    tree_->setHeaderLabels({tr("Date"), tr("Description"), tr("Modalities"), tr("Accession"), tr("Instances"), tr("Patient name"),
                            tr("Patient ID"), tr("Instance UID")});
    tree_->header()->setSectionResizeMode(col(StudyColumn::Description), QHeaderView::Stretch);
    tree_->setSelectionMode(QAbstractItemView::SingleSelection);
    tree_->setAlternatingRowColors(true);
    tree_->setRootIsDecorated(true);
    v->addWidget(tree_, 1);

    auto* pager = new QHBoxLayout;
    pageLabel_ = new QLabel;
    prevButton_ = new QPushButton(tr("◀ Previous"));
    nextButton_ = new QPushButton(tr("Next ▶"));
    pager->addWidget(pageLabel_, 1);
    pager->addWidget(prevButton_);
    pager->addWidget(nextButton_);
    v->addLayout(pager);

    auto* bottom = new QHBoxLayout;
    status_ = new QLabel;
    status_->setWordWrap(true);
    status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setVisible(false);
    cancelButton_ = new QPushButton(tr("Cancel"));
    retrieveButton_ = new QPushButton(tr("Retrieve"));
    auto* close = new QPushButton(tr("Close"));
    bottom->addWidget(status_, 2);
    bottom->addWidget(progress_, 1);
    bottom->addWidget(cancelButton_);
    bottom->addWidget(retrieveButton_);
    bottom->addWidget(close);
    v->addLayout(bottom);

    connect(searchButton_, &QPushButton::clicked, this, &QueryRetrieveDialog::search);
    for (QLineEdit* e : {patientId_, patientName_, dateFrom_, dateTo_, accession_, description_})
        connect(e, &QLineEdit::returnPressed, this, &QueryRetrieveDialog::search);
    connect(retrieveButton_, &QPushButton::clicked, this, &QueryRetrieveDialog::retrieveSelected);
    connect(cancelButton_, &QPushButton::clicked, this, &QueryRetrieveDialog::cancel);
    connect(prevButton_, &QPushButton::clicked, this, [this] { showPage(page_ - 1); });
    connect(nextButton_, &QPushButton::clicked, this, [this] { showPage(page_ + 1); });
    connect(showPhi_, &QCheckBox::toggled, this, &QueryRetrieveDialog::refreshPhiColumns);
    connect(tree_, &QTreeWidget::itemSelectionChanged, this, &QueryRetrieveDialog::updateButtons);
    connect(tree_, &QTreeWidget::itemDoubleClicked, this, [this] { retrieveSelected(); });
    connect(close, &QPushButton::clicked, this, [this] {
        cancel();
        reject();
    });
    reloadNodes();
    refreshPhiColumns();
    setBusy(false, {});
}

QueryRetrieveDialog::~QueryRetrieveDialog() {
    cancel();
    watcher_.waitForFinished();
    seriesWatcher_.waitForFinished();
}

void QueryRetrieveDialog::reloadNodes() {
    QString error;
    config_ = loadNodesInto(nodeBox_, error);
    try {
        const auto folder = config_.cache.folder.empty() ? net::defaultStudyCacheFolder() : config_.cache.folder;
        cache_ = std::make_unique<net::StudyCache>(folder, static_cast<std::uint64_t>(std::llround(config_.cache.maxGib * 1073741824.0)));
    } catch (const std::exception& e) {
        cache_.reset();
        if (error.isEmpty()) error = QString::fromStdString(e.what());
    }
    if (!error.isEmpty()) showStatus(error, true);
    else if (cache_)
        showStatus(tr("Study cache: %1 (limit %2 GiB)").arg(QString::fromStdString(cache_->folder().string())).arg(config_.cache.maxGib));
}

QLineEdit* QueryRetrieveDialog::field(const char* name) const {
    const std::string n = name;
    if (n == "patient_id") return patientId_;
    if (n == "patient_name") return patientName_;
    if (n == "date_from") return dateFrom_;
    if (n == "date_to") return dateTo_;
    if (n == "accession") return accession_;
    if (n == "description") return description_;
    return nullptr;
}

QString QueryRetrieveDialog::statusText() const { return status_->text(); }

bool QueryRetrieveDialog::busy() const { return watcher_.isRunning(); }

void QueryRetrieveDialog::cancel() { cancel_->store(true); }

void QueryRetrieveDialog::showStatus(const QString& text, bool error) {
    status_->setText(text);
    status_->setStyleSheet(error ? "color: #e06c60;" : "");
    if (error) lastError_ = text;
}

void QueryRetrieveDialog::setBusy(bool b, const QString& what) {
    progress_->setVisible(b);
    progress_->setValue(0);
    cancelButton_->setEnabled(b);
    searchButton_->setEnabled(!b);
    nodeBox_->setEnabled(!b);
    if (!what.isEmpty()) showStatus(what);
    updateButtons();
    if (b) retrieveButton_->setEnabled(false);  // the work is not under way yet: busy() still says no
}

void QueryRetrieveDialog::updateButtons() {
    retrieveButton_->setEnabled(!busy() && !tree_->selectedItems().isEmpty());
    prevButton_->setEnabled(page_ > 0);
    nextButton_->setEnabled(page_ + 1 < pageCount());
}

void QueryRetrieveDialog::refreshPhiColumns() {
    const bool show = showPhi_->isChecked();
    tree_->setColumnHidden(col(StudyColumn::PatientName), !show);
    tree_->setColumnHidden(col(StudyColumn::PatientId), !show);
    if (found_) showPage(page_);  // the cells are filled only while shown
}

std::optional<net::StudyQuery> QueryRetrieveDialog::formQuery() {
    net::StudyQuery q;
    q.patientId = patientId_->text().trimmed().toStdString();
    q.patientName = patientName_->text().trimmed().toStdString();
    q.dateFrom = dateFrom_->text().trimmed().toStdString();
    q.dateTo = dateTo_->text().trimmed().toStdString();
    q.modality = modality_->currentText().trimmed().toUpper().toStdString();
    q.accessionNumber = accession_->text().trimmed().toStdString();
    q.studyDescription = description_->text().trimmed().toStdString();
    for (const std::string* d : {&q.dateFrom, &q.dateTo})
        if (!d->empty() && d->size() != 8) {
            showStatus(tr("Study date '%1' is not YYYYMMDD").arg(QString::fromStdString(*d)), true);
            return std::nullopt;
        }
    return q;
}

std::unique_ptr<net::ArchiveClient> QueryRetrieveDialog::client(QString& error) const {
    const std::string name = nodeBox_->currentText().toStdString();
    if (name.empty()) {
        error = tr("No archive node chosen (none configured in pacs.json?)");
        return nullptr;
    }
    try {
        return net::makeArchiveClient(net::resolveNode(config_, name), config_);
    } catch (const std::exception& e) {
        error = QString::fromStdString(e.what());
        return nullptr;
    }
}

void QueryRetrieveDialog::search() {
    if (busy()) return;
    const auto q = formQuery();
    if (!q) return;
    QString clientError;
    std::shared_ptr<net::ArchiveClient> c = client(clientError);
    if (!c) {
        showStatus(clientError, true);
        emit failed(clientError);
        return;
    }
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    const QString node = QString::fromStdString(c->node().name);
    setBusy(true, tr("Searching %1…").arg(node));
    progress_->setRange(0, 0);  // C-FIND reports no fraction: a busy bar
    const std::size_t max = maxStudies_;
    QPointer<QueryRetrieveDialog> self(this);
    watcher_.setFuture(QtConcurrent::run([self, c, query = *q, max, node] {
        std::shared_ptr<net::FindResult> result;
        QString error;
        try {
            // The studies only: a series search per study of thousands would hold page 1 back.
            result = std::make_shared<net::FindResult>(c->find(query, max, false));
        } catch (const std::exception& e) {
            error = QString::fromStdString(e.what());
        }
        QMetaObject::invokeMethod(self, [self, c, result, error, node] {
            if (!self) return;
            self->progress_->setRange(0, 1000);
            self->setBusy(false, {});
            if (!error.isEmpty()) {
                self->showStatus(self->tr("Search of %1 failed: %2").arg(node, error), true);
                emit self->failed(self->lastError_);
                return;
            }
            self->found_ = result;
            self->seriesLoaded_.assign(result->studies.size(), 0);
            self->foundClient_ = c;
            self->foundNode_ = node.toStdString();
            self->showPage(0);
            const auto n = result->studies.size();
            self->showStatus(result->truncated
                                 ? self->tr("More than %1 studies match on %2: the first %1 are listed; narrow the search").arg(n).arg(node)
                                 : (n == 1 ? self->tr("1 study matches on %1").arg(node)
                                           : self->tr("%1 studies match on %2").arg(n).arg(node)));
            if (self->tree_->topLevelItemCount() > 0) self->tree_->setCurrentItem(self->tree_->topLevelItem(0));
            emit self->searched(int(result->studies.size()));
        });
    }));
}

void QueryRetrieveDialog::setPageSize(int n) {
    pageSize_ = std::max(1, n);
    if (found_) showPage(0);
}

int QueryRetrieveDialog::pageCount() const {
    const int n = int(studyCount());
    return n == 0 ? 0 : (n + pageSize_ - 1) / pageSize_;
}

void QueryRetrieveDialog::fetchSeriesOfPage() {
    if (!found_ || !foundClient_) return;
    if (seriesFetching_) return;  // the page is looked at again when the fetch under way is in
    const int first = page_ * pageSize_, last = std::min(int(found_->studies.size()), first + pageSize_);
    std::vector<std::pair<int, std::string>> wanted;
    for (int i = first; i < last; ++i)
        if (!seriesLoaded_[static_cast<size_t>(i)]) wanted.emplace_back(i, found_->studies[static_cast<size_t>(i)].studyInstanceUid);
    if (wanted.empty()) return;
    seriesFetching_ = true;
    QPointer<QueryRetrieveDialog> self(this);
    seriesWatcher_.setFuture(QtConcurrent::run([self, c = foundClient_, found = found_, wanted] {
        std::vector<std::pair<int, std::vector<net::SeriesMatch>>> got;
        QString error;
        for (const auto& [i, uid] : wanted) {
            try {
                got.emplace_back(i, c->findSeries(uid));
            } catch (const std::exception& e) {
                error = QString::fromStdString(e.what());
                break;
            }
        }
        QMetaObject::invokeMethod(self, [self, found, wanted, got = std::move(got), error] {
            if (!self) return;
            self->seriesFetching_ = false;
            if (self->found_ != found) return self->fetchSeriesOfPage();  // a new search came meanwhile
            for (const auto& [i, series] : got) self->found_->studies[static_cast<size_t>(i)].series = series;
            // Those that failed too: shown without series (the status says why), not asked again and again.
            for (const auto& w : wanted) self->seriesLoaded_[static_cast<size_t>(w.first)] = 1;
            if (!error.isEmpty()) self->showStatus(self->tr("Listing the series failed: %1").arg(error), true);
            self->showPage(self->page_);
        });
    }));
}

void QueryRetrieveDialog::showPage(int page) {
    // The row chosen stays chosen when the page is drawn again (its series came).
    int chosenStudy = -1, chosenSeries = -1;
    if (QTreeWidgetItem* cur = tree_->currentItem()) {
        chosenStudy = cur->data(0, kStudyRole).toInt();
        chosenSeries = cur->data(0, kSeriesRole).toInt();
    }
    tree_->clear();
    const int pages = pageCount();
    page_ = std::clamp(page, 0, std::max(0, pages - 1));
    if (!found_ || pages == 0) {
        pageLabel_->setText(found_ ? tr("No study matches") : QString());
        updateButtons();
        return;
    }
    const bool phi = showPhi_->isChecked();
    const int first = page_ * pageSize_, last = std::min(int(found_->studies.size()), first + pageSize_);
    for (int i = first; i < last; ++i) {
        const net::StudyMatch& s = found_->studies[static_cast<size_t>(i)];
        auto* item = new QTreeWidgetItem(tree_);
        item->setText(col(StudyColumn::Date), dicomDate(s.studyDate));
        item->setText(col(StudyColumn::Description), QString::fromStdString(s.studyDescription));
        item->setText(col(StudyColumn::Modalities), QString::fromStdString(s.modalitiesInStudy));
        item->setText(col(StudyColumn::Accession), QString::fromStdString(s.accessionNumber));
        item->setText(col(StudyColumn::Instances), count(s.instances));
        // Patient identity is put into the table only while it is shown (the PHI rule).
        if (phi) {
            item->setText(col(StudyColumn::PatientName), QString::fromStdString(s.patientName));
            item->setText(col(StudyColumn::PatientId), QString::fromStdString(s.patientId));
        }
        item->setText(col(StudyColumn::Uid), QString::fromStdString(s.studyInstanceUid));
        item->setData(0, kStudyRole, i);
        item->setData(0, kSeriesRole, -1);
        if (i == chosenStudy && chosenSeries < 0) tree_->setCurrentItem(item);
        if (!seriesLoaded_[static_cast<size_t>(i)]) {
            auto* placeholder = new QTreeWidgetItem(item);
            placeholder->setText(col(StudyColumn::Description), tr("listing the series…"));
            placeholder->setFlags(Qt::NoItemFlags);
            placeholder->setData(0, kStudyRole, i);
            placeholder->setData(0, kSeriesRole, -2);
        }
        for (size_t k = 0; k < s.series.size(); ++k) {
            const net::SeriesMatch& m = s.series[k];
            auto* child = new QTreeWidgetItem(item);
            child->setText(col(StudyColumn::Date), m.seriesNumber ? tr("series %1").arg(*m.seriesNumber) : tr("series"));
            child->setText(col(StudyColumn::Description), QString::fromStdString(m.seriesDescription));
            child->setText(col(StudyColumn::Modalities), QString::fromStdString(m.modality));
            child->setText(col(StudyColumn::Instances), count(m.instances));
            child->setText(col(StudyColumn::Uid), QString::fromStdString(m.seriesInstanceUid));
            child->setData(0, kStudyRole, i);
            child->setData(0, kSeriesRole, int(k));
            if (i == chosenStudy && int(k) == chosenSeries) tree_->setCurrentItem(child);
        }
        item->setExpanded(true);
    }
    for (int c = 0; c < tree_->columnCount(); ++c)
        if (c != col(StudyColumn::Description)) tree_->resizeColumnToContents(c);
    pageLabel_->setText(tr("%1%2 · page %3 of %4 (studies %5–%6)")
                            .arg(found_->studies.size() == 1 ? tr("1 study") : tr("%1 studies").arg(found_->studies.size()))
                            .arg(found_->truncated ? tr(" (search cut off)") : QString())
                            .arg(page_ + 1)
                            .arg(pages)
                            .arg(first + 1)
                            .arg(last));
    updateButtons();
    fetchSeriesOfPage();
}

void QueryRetrieveDialog::retrieveSelected() {
    if (busy() || !found_ || tree_->selectedItems().isEmpty()) return;
    if (!cache_) return showStatus(tr("No study cache folder (set cache.folder in pacs.json, or HOME)"), true);
    const QTreeWidgetItem* item = tree_->selectedItems().front();
    const int si = item->data(0, kStudyRole).toInt(), ki = item->data(0, kSeriesRole).toInt();
    const net::StudyMatch study = found_->studies.at(static_cast<size_t>(si));
    std::vector<std::string> series;
    if (ki >= 0) series.push_back(study.series.at(static_cast<size_t>(ki)).seriesInstanceUid);
    else
        for (const auto& m : study.series) series.push_back(m.seriesInstanceUid);
    if (series.empty() && seriesLoaded_[static_cast<size_t>(si)]) return showStatus(tr("The archive lists no series for this study"), true);
    QString clientError;
    std::shared_ptr<net::ArchiveClient> c = client(clientError);
    if (!c) {
        showStatus(clientError, true);
        emit failed(clientError);
        return;
    }
    std::filesystem::path folder;
    try {
        folder = ki >= 0 ? cache_->seriesFolder(study.studyInstanceUid, series.front()) : cache_->studyFolder(study.studyInstanceUid);
        cache_->touch(study.studyInstanceUid);
    } catch (const std::exception& e) {
        return showStatus(QString::fromStdString(e.what()), true);
    }
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    retrieving_ = study.studyInstanceUid;
    const QString node = QString::fromStdString(c->node().name);
    setBusy(true, tr("Retrieving from %1…").arg(node));
    auto cancelFlag = cancel_;
    auto cache = std::make_shared<net::StudyCache>(*cache_);
    const std::string openStudy = openStudy_;
    const ProgressCallback observer = observer_;
    QPointer<QueryRetrieveDialog> self(this);
    watcher_.setFuture(QtConcurrent::run([self, c, cache, study, series, folder, node, cancelFlag, openStudy, observer]() mutable {
        QString error, summary;
        std::int64_t received = 0, present = 0, failedCount = 0;
        try {
            // A study whose series were not listed yet (its page is still being filled in).
            if (series.empty())
                for (const auto& m : c->findSeries(study.studyInstanceUid)) series.push_back(m.seriesInstanceUid);
            if (series.empty()) throw InputError("the archive lists no series for this study");
            for (size_t k = 0; k < series.size(); ++k) {
                const QString part = series.size() > 1 ? QObject::tr("series %1 of %2 · ").arg(k + 1).arg(series.size()) : QString();
                const net::RetrieveResult r = c->retrieve(
                    study.studyInstanceUid, series[k], cache->seriesFolder(study.studyInstanceUid, series[k]),
                    [self, cancelFlag, observer, part, k, n = series.size()](const ProgressReport& p) {
                        const double f = (double(k) + p.fraction) / double(n);
                        const QString text = part + QObject::tr("%1 of %2 instances").arg(p.done).arg(p.total);
                        QMetaObject::invokeMethod(self, [self, f, text] {
                            if (!self) return;
                            self->progress_->setValue(int(f * 1000));
                            self->progress_->setFormat(text);
                        });
                        if (observer && !observer(p)) cancelFlag->store(true);
                        return !cancelFlag->load();
                    });
                received += r.received;
                present += r.present;
                failedCount += r.failed;
            }
            // Over the limit: the oldest studies go, never this one or the one open.
            const auto evicted = cache->evict({study.studyInstanceUid, openStudy});
            summary = QObject::tr("%1 instances received, %2 already in the cache").arg(received).arg(present);
            if (failedCount) summary += QObject::tr(", %1 failed on the archive").arg(failedCount);
            if (!evicted.empty()) summary += QObject::tr("; %n older studies evicted from the cache", nullptr, int(evicted.size()));
        } catch (const Cancelled&) {
            error = QObject::tr("Retrieve cancelled: the instances already complete stay in the cache and the next retrieve "
                                "fetches only the rest");
        } catch (const std::exception& e) {
            error = QObject::tr("Retrieve from %1 failed: %2").arg(node, QString::fromStdString(e.what()));
        }
        QMetaObject::invokeMethod(self, [self, error, summary, folder, study] {
            if (!self) return;
            self->retrieving_.clear();
            self->setBusy(false, {});
            if (!error.isEmpty()) {
                self->showStatus(error, true);
                emit self->failed(error);
                return;
            }
            self->showStatus(summary);
            self->openStudy_ = study.studyInstanceUid;
            emit self->retrieved(QString::fromStdString(folder.string()), QString::fromStdString(study.studyInstanceUid));
        });
    }));
}

}  // namespace hdrvr::viewer
