// File → Query/Retrieve… and File → Send to PACS… against an Orthanc the test starts
// (tests/support/orthanc_server.h) and fills with the shared CT series, with a pacs.json of the
// test's own: the search lists the study with its series and no patient identity until asked, a
// retrieve fills the study cache and opens the series browser, a cancelled retrieve keeps only
// complete instances and the next one fetches only the rest, a wrong AE title is a message naming
// the node, the event loop keeps turning while a retrieve runs, credentials over plain http are
// warned of, and the current rendering sent as a Secondary Capture is found in the archive.
#include "qt_test_env.h"

#include "app/viewer/import_dialog.h"
#include "app/viewer/main_window.h"
#include "app/viewer/query_retrieve_dialog.h"
#include "app/viewer/send_dialog.h"
#include "dicom/net/dimse_client.h"
#include "support/orthanc_server.h"

#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QProgressBar>
#include <QTreeWidget>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;
namespace fs = std::filesystem;

namespace {

const fs::path kGe = fs::path(HDRVR_SHARED_DATA) / "ct_head_ge_tilt_varspacing" / "dicom";
constexpr int kGeInstances = 28;

// Orthanc filled with the CT series and a pacs.json naming it twice (once with a wrong AE title),
// with the study cache in a folder of the test's own.
struct Archive {
    fs::path dir = fs::path(viewer_test::tempDir().toStdString());
    test::OrthancServer orthanc{dir / "orthanc", "HDRVR", test::freeLoopbackPort()};
    fs::path cache = dir / "cache";

    Archive() {
        fs::create_directories(dir / "config" / "hdrvr");
        std::ofstream(dir / "config" / "hdrvr" / "pacs.json")
            << R"({"ae_title": "HDRVR", "timeouts_s": {"connect": 5, "acse": 10, "dimse": 20},
                  "cache": {"folder": ")" << cache.string() << R"(", "max_gib": 1},
                  "nodes": [{"name": "test-archive", "ae_title": "ORTHANC", "host": "127.0.0.1", "port": )"
            << orthanc.dicomPort() << R"(},
                            {"name": "wrong-title", "ae_title": "NOT_ORTHANC", "host": "127.0.0.1", "port": )"
            << orthanc.dicomPort() << "}]}";
        ::setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
        sent = dicom::net::sendFiles(node(), {}, {kGe}).sent;
    }
    ~Archive() { ::unsetenv("XDG_CONFIG_HOME"); }
    // The archive inline (AET@HOST:PORT), for the test's own sends and finds.
    dicom::net::PacsNode node() const { return dicom::net::resolveNode({}, orthanc.node()); }
    std::int64_t sent = 0;
};

int dcmFiles(const fs::path& dir, int* others = nullptr) {
    int n = 0;
    if (others) *others = 0;
    if (!fs::exists(dir)) return 0;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        if (e.path().extension() == ".dcm") ++n;
        else if (others && e.path().filename() != ".last-used") ++*others;
    }
    return n;
}

bool search(QueryRetrieveDialog* d, const QString& node) {
    d->nodeBox()->setCurrentText(node);
    bool done = false, failed = false;
    auto a = QObject::connect(d, &QueryRetrieveDialog::searched, [&] { done = true; });
    auto b = QObject::connect(d, &QueryRetrieveDialog::failed, [&] { failed = true; });
    d->search();
    const bool ok = waitFor([&] { return done || failed; });
    QObject::disconnect(a);
    QObject::disconnect(b);
    return ok && done;
}

TEST(QueryRetrieveDialog, SearchRetrieveCancelAndResumeIntoTheCacheThenTheSeriesBrowser) {
    Archive archive;
    ASSERT_EQ(archive.sent, kGeInstances);
    MainWindow w;
    w.setRenderSize(64);
    w.show();
    QueryRetrieveDialog* d = w.showQueryRetrieve();
    ASSERT_EQ(d->nodeBox()->count(), 2) << d->statusText().toStdString();
    EXPECT_EQ(d->cache()->folder(), archive.cache) << "the cache folder of pacs.json";

    ASSERT_TRUE(search(d, "test-archive")) << d->lastError().toStdString();
    ASSERT_EQ(d->studyCount(), 1u);
    ASSERT_TRUE(waitFor([&] { return !d->seriesPending(); })) << "the shown page's series come in the background";
    QTreeWidget* tree = d->tree();
    ASSERT_EQ(tree->topLevelItemCount(), 1);
    QTreeWidgetItem* study = tree->topLevelItem(0);
    ASSERT_EQ(study->childCount(), 1);
    QTreeWidgetItem* series = study->child(0);
    EXPECT_EQ(series->text(int(StudyColumn::Modalities)), "CT");
    EXPECT_EQ(series->text(int(StudyColumn::Instances)), QString::number(kGeInstances));
    EXPECT_TRUE(tree->isColumnHidden(int(StudyColumn::PatientName))) << "patient identity hidden by default";
    EXPECT_TRUE(tree->isColumnHidden(int(StudyColumn::PatientId)));
    EXPECT_TRUE(study->text(int(StudyColumn::PatientName)).isEmpty()) << "not even in a hidden cell";
    EXPECT_NE(d->statusText().indexOf("1 study matches on test-archive"), -1) << d->statusText().toStdString();
    EXPECT_TRUE(d->grab().save(viewer_test::artifactPath("viewer_query_retrieve.png")));

    d->showPatientDetails()->setChecked(true);
    EXPECT_FALSE(tree->isColumnHidden(int(StudyColumn::PatientId)));
    EXPECT_FALSE(tree->topLevelItem(0)->text(int(StudyColumn::PatientId)).isEmpty()) << "shown once asked for";
    d->showPatientDetails()->setChecked(false);

    // Cancel once 5 instances are complete (the observer runs on the retrieve's thread and holds it
    // there until the GUI has drawn the progress, for the screenshot).
    std::atomic<bool> atFive{false}, shot{false};
    d->setRetrieveObserver([&](const ProgressReport& p) {
        if (p.done < 5) return true;
        atFive = true;
        while (!shot) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        return false;
    });
    tree->setCurrentItem(tree->topLevelItem(0)->child(0));
    const std::string studyUid = tree->topLevelItem(0)->text(int(StudyColumn::Uid)).toStdString();
    const std::string seriesUid = tree->topLevelItem(0)->child(0)->text(int(StudyColumn::Uid)).toStdString();
    const fs::path folder = d->cache()->seriesFolder(studyUid, seriesUid);
    QString failure;
    QObject::connect(d, &QueryRetrieveDialog::failed, [&](const QString& m) { failure = m; });
    d->retrieveSelected();
    EXPECT_TRUE(d->busy()) << "the retrieve runs in the background";
    ASSERT_TRUE(waitFor([&] { return atFive.load(); }));
    waitFor([] { return false; }, 200);  // let the queued progress reach the bar
    EXPECT_GT(d->progressBar()->value(), 0);
    EXPECT_TRUE(d->grab().save(viewer_test::artifactPath("viewer_query_retrieve_progress.png")));
    shot = true;
    ASSERT_TRUE(waitFor([&] { return !d->busy() && !failure.isEmpty(); }));
    EXPECT_NE(failure.indexOf("cancelled"), -1) << failure.toStdString();
    int others = 0;
    const int kept = dcmFiles(folder, &others);
    EXPECT_GE(kept, 5);
    EXPECT_LT(kept, kGeInstances);
    EXPECT_EQ(others, 0) << "no partial instance left in " << folder;

    // The second retrieve fetches only the rest, then the series browser opens on the folder.
    d->setRetrieveObserver({});
    QString retrievedFolder;
    QObject::connect(d, &QueryRetrieveDialog::retrieved, [&](const QString& f) { retrievedFolder = f; });
    d->retrieveSelected();
    ASSERT_TRUE(waitFor([&] { return !retrievedFolder.isEmpty() || (!d->busy() && failure.indexOf("failed") != -1); }))
        << failure.toStdString();
    ASSERT_FALSE(retrievedFolder.isEmpty()) << failure.toStdString();
    EXPECT_EQ(fs::path(retrievedFolder.toStdString()), folder);
    EXPECT_EQ(dcmFiles(folder), kGeInstances);
    EXPECT_NE(d->statusText().indexOf(QString("%1 instances received, %2 already in the cache").arg(kGeInstances - kept).arg(kept)), -1)
        << d->statusText().toStdString();
    auto* browser = w.findChild<ImportDialog*>();
    ASSERT_TRUE(browser);
    ASSERT_TRUE(waitFor([&] { return browser->scanResult() && !browser->busy(); })) << browser->lastError().toStdString();
    ASSERT_EQ(browser->scanResult()->series.size(), 1u);
    EXPECT_EQ(browser->scanResult()->series[0].slices, kGeInstances);
}

TEST(QueryRetrieveDialog, AWrongAeTitleIsAMessageNamingTheNode) {
    Archive archive;
    QueryRetrieveDialog d;
    QString failure;
    QObject::connect(&d, &QueryRetrieveDialog::failed, [&](const QString& m) { failure = m; });
    EXPECT_FALSE(search(&d, "wrong-title"));
    EXPECT_NE(failure.indexOf("wrong-title"), -1) << failure.toStdString();
    EXPECT_NE(d.statusText().indexOf("wrong-title"), -1);
    EXPECT_EQ(d.tree()->topLevelItemCount(), 0);
}

TEST(QueryRetrieveDialog, ALargeAnswerIsBoundedAndPaged) {
    Archive archive;
    // A second study: the phantom, written and sent like any other.
    const fs::path phantom = archive.dir / "phantom";
    ASSERT_EQ(std::system(("'" HDRVR_BIN_DIR "/hdrvr' phantom --size 16 --slices 2 --out '" + phantom.string() + "' > /dev/null").c_str()), 0);
    ASSERT_EQ(dicom::net::sendFiles(archive.node(), {}, {phantom}).sent, 2);
    QueryRetrieveDialog d;
    d.setPageSize(1);
    ASSERT_TRUE(search(&d, "test-archive"));
    EXPECT_EQ(d.studyCount(), 2u);
    EXPECT_EQ(d.pageCount(), 2);
    EXPECT_EQ(d.tree()->topLevelItemCount(), 1) << "one study a page";
    ASSERT_TRUE(waitFor([&] { return !d.seriesPending(); }));
    ASSERT_EQ(d.tree()->topLevelItem(0)->childCount(), 1);
    EXPECT_FALSE(d.tree()->topLevelItem(0)->child(0)->text(int(StudyColumn::Uid)).isEmpty()) << "page 1's series listed";
    const QString first = d.tree()->topLevelItem(0)->text(int(StudyColumn::Uid));
    // The other study's series are asked for only once its page is shown, without blocking it.
    d.showPage(1);
    EXPECT_EQ(d.page(), 1);
    EXPECT_NE(d.tree()->topLevelItem(0)->text(int(StudyColumn::Uid)), first);
    EXPECT_TRUE(d.seriesPending());
    ASSERT_EQ(d.tree()->topLevelItem(0)->childCount(), 1);
    EXPECT_NE(d.tree()->topLevelItem(0)->child(0)->text(int(StudyColumn::Description)).indexOf("listing the series"), -1);
    ASSERT_TRUE(waitFor([&] { return !d.seriesPending(); }));
    ASSERT_EQ(d.tree()->topLevelItem(0)->childCount(), 1);
    EXPECT_EQ(d.tree()->topLevelItem(0)->child(0)->text(int(StudyColumn::Modalities)), "CT") << "the phantom's series, listed";
    // Bounded: asked for at most one study, the archive's answer is cut off and says so.
    d.setMaxStudies(1);
    ASSERT_TRUE(search(&d, "test-archive"));
    EXPECT_EQ(d.studyCount(), 1u);
    EXPECT_NE(d.statusText().indexOf("More than 1 studies match"), -1) << d.statusText().toStdString();
}

// The GUI thread stays responsive while a retrieve runs in the dialog's worker: a timer asking for
// a tick every 5 ms measures the event loop's longest pause while 256 instances (128 MiB) come by
// C-GET from the test's Orthanc, each reporting its progress to the bar. A retrieve on the GUI
// thread would stall the loop for the whole retrieve.
TEST(QueryRetrieveDialog, TheEventLoopKeepsTurningWhileARetrieveRuns) {
    Archive archive;
    const fs::path phantom = archive.dir / "phantom";
    ASSERT_EQ(std::system(("'" HDRVR_BIN_DIR "/hdrvr' phantom --size 512 --slices 256 --out '" + phantom.string() + "' > /dev/null").c_str()), 0);
    ASSERT_EQ(dicom::net::sendFiles(archive.node(), {}, {phantom}).sent, 256);
    QueryRetrieveDialog d;
    d.show();
    ASSERT_TRUE(search(&d, "test-archive")) << d.lastError().toStdString();
    ASSERT_TRUE(waitFor([&] { return !d.seriesPending(); }));
    QTreeWidgetItem* series = nullptr;
    for (int i = 0; i < d.tree()->topLevelItemCount(); ++i)
        if (d.tree()->topLevelItem(i)->text(int(StudyColumn::Instances)) == "256" && d.tree()->topLevelItem(i)->childCount() == 1)
            series = d.tree()->topLevelItem(i)->child(0);
    ASSERT_TRUE(series) << "the phantom's study and its one series";
    d.tree()->setCurrentItem(series);

    viewer_test::EventLoopGaps gaps;
    QString folder, failure;
    QObject::connect(&d, &QueryRetrieveDialog::retrieved, [&](const QString& f) { folder = f; });
    QObject::connect(&d, &QueryRetrieveDialog::failed, [&](const QString& m) { failure = m; });
    gaps.start();
    d.retrieveSelected();
    ASSERT_TRUE(waitFor([&] { return !folder.isEmpty() || !failure.isEmpty(); }, 120000));
    const double wallMs = gaps.elapsedMs();
    gaps.stop();
    const double longestGapMs = gaps.longestGapMs();
    ASSERT_TRUE(failure.isEmpty()) << failure.toStdString();
    EXPECT_EQ(dcmFiles(folder.toStdString()), 256);
    std::printf("query/retrieve: 256 instances (128 MiB) by C-GET in %.0f ms; event loop %d ticks, longest gap %.0f ms\n", wallMs,
                gaps.ticks(), longestGapMs);
    // The GUI thread only moves the progress bar (one queued call an instance). 250 ms, as for the
    // preset gallery, leaves room for other builds loading both cores, and is shorter than the
    // retrieve itself (0.36-0.58 s measured, 16-18 ms longest gap), which a retrieve on the GUI thread
    // would stall it for.
    EXPECT_LT(longestGapMs, 250);
    EXPECT_LT(longestGapMs, wallMs) << "the loop turned during the retrieve, not only before and after it";
    EXPECT_GT(gaps.ticks(), 2);
}

// Credentials over plain http to a host beyond the loopback: both dialogs warn while that node is
// chosen (and still let it be used); loopback http and https say nothing.
TEST(QueryRetrieveDialog, CredentialsOverPlainHttpAreWarnedOfWhileThatNodeIsChosen) {
    const fs::path dir = fs::path(viewer_test::tempDir().toStdString());
    fs::create_directories(dir / "config" / "hdrvr");
    const fs::path secret = dir / "config" / "hdrvr" / "web.credentials";
    std::ofstream(secret) << "reader:secret\n";
    fs::permissions(secret, fs::perms::owner_read | fs::perms::owner_write);
    std::ofstream(dir / "config" / "hdrvr" / "pacs.json")
        << R"({"nodes": [{"name": "a-plain", "url": "http://pacs.example.org/dicom-web", "credentials": "web.credentials"},
                         {"name": "b-local", "url": "http://127.0.0.1:8042/dicom-web", "credentials": "web.credentials"},
                         {"name": "c-secure", "url": "https://pacs.example.org/dicom-web", "credentials": "web.credentials"}]})";
    ::setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
    QueryRetrieveDialog qr;
    SendDialog send;
    ::unsetenv("XDG_CONFIG_HOME");
    for (const auto& [box, label] : {std::pair{qr.nodeBox(), qr.nodeWarning()}, std::pair{send.nodeBox(), send.nodeWarning()}}) {
        ASSERT_EQ(box->count(), 3);
        EXPECT_EQ(box->currentText(), "a-plain");
        EXPECT_FALSE(label->isHidden()) << "the first node, chosen as the box fills, is warned of";
        EXPECT_NE(label->text().indexOf("plain http"), -1) << label->text().toStdString();
        EXPECT_NE(label->text().indexOf("pacs.example.org"), -1) << label->text().toStdString();
        EXPECT_EQ(label->text().indexOf("reader:secret"), -1) << "never what the file holds";
        box->setCurrentIndex(1);
        EXPECT_TRUE(label->isHidden()) << "http to the loopback is fine";
        box->setCurrentIndex(2);
        EXPECT_TRUE(label->isHidden()) << "https is fine";
        box->setCurrentIndex(0);
        EXPECT_FALSE(label->isHidden());
    }
    EXPECT_TRUE(qr.grab().save(viewer_test::artifactPath("viewer_query_retrieve_plain_http.png")));
}

TEST(SendDialog, TheCurrentRenderingGoesToTheArchiveAsANewSeriesOfTheOpenStudy) {
    Archive archive;
    MainWindow w;
    w.setRenderSize(64);
    w.show();
    EXPECT_EQ(w.showSendToPacs(), nullptr) << "nothing of a study open yet";
    auto series = viewer_test::loadFirstVolume(kGe);
    ASSERT_TRUE(series);
    w.openVolume(series);
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    SendDialog* d = w.showSendToPacs();
    ASSERT_TRUE(d);
    EXPECT_TRUE(d->grab().save(viewer_test::artifactPath("viewer_send_to_pacs.png")));

    QString failure;
    QObject::connect(d, &SendDialog::failed, [&](const QString& m) { failure = m; });
    d->nodeBox()->setCurrentText("wrong-title");
    d->send();
    ASSERT_TRUE(waitFor([&] { return !failure.isEmpty() && !d->busy(); }));
    EXPECT_NE(failure.indexOf("wrong-title"), -1) << failure.toStdString();

    QString sentSeries;
    QObject::connect(d, &SendDialog::sent, [&](const QString&, const QString& uid) { sentSeries = uid; });
    d->nodeBox()->setCurrentText("test-archive");
    d->send();
    EXPECT_TRUE(d->busy()) << "sending runs in the background";
    ASSERT_TRUE(waitFor([&] { return !sentSeries.isEmpty() || (!d->busy() && failure.indexOf("test-archive") != -1); }))
        << failure.toStdString();
    ASSERT_FALSE(sentSeries.isEmpty()) << failure.toStdString();

    const auto found = dicom::net::findStudies(archive.node(), {}, {}, true);
    ASSERT_EQ(found.studies.size(), 1u) << "the capture is in the CT's study";
    bool seen = false;
    for (const auto& s : found.studies[0].series)
        if (s.seriesInstanceUid == sentSeries.toStdString()) {
            seen = true;
            EXPECT_EQ(s.modality, "OT");
            EXPECT_EQ(s.instances, 1);
        }
    EXPECT_TRUE(seen);
}

}  // namespace
