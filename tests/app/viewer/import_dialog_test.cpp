// Import: scanning and loading off the GUI thread, with the browser filled in; broken input gives a
// message, never a crash.
#include "qt_test_env.h"

#include "app/viewer/import_dialog.h"
#include "app/viewer/main_window.h"
#include "app/viewer/synthetic_head.h"
#include "render/io/nrrd.h"

#include <QFile>
#include <QTableWidget>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;

namespace {
const std::filesystem::path kData = HDRVR_SHARED_DATA;

TEST(ImportDialog, ScansAndLoadsTheStanfordHead) {
    const auto folder = kData / "vol_stanford_cthead";
    if (!std::filesystem::exists(folder)) GTEST_SKIP() << "shared data " << folder << " absent";
    MainWindow w;
    w.setRenderSize(96);
    w.show();
    ImportDialog* d = w.showImport(QString::fromStdString(folder.string()));
    int series = -1;
    QObject::connect(d, &ImportDialog::scanned, [&](int n) { series = n; });
    ASSERT_TRUE(waitFor([&] { return series >= 0; }));
    ASSERT_EQ(series, 1);
    EXPECT_EQ(d->table()->rowCount(), 1);
    EXPECT_EQ(d->table()->item(0, 6)->text(), "113");
    EXPECT_TRUE(d->grab().save(viewer_test::artifactPath("viewer_import_dialog.png")));
    bool opened = false;
    QObject::connect(&w, &MainWindow::volumeOpened, [&] { opened = true; });
    d->load(0);
    EXPECT_TRUE(d->busy()) << "loading runs in the background";
    ASSERT_TRUE(waitFor([&] { return opened; }));
    ASSERT_TRUE(w.volume());
    EXPECT_EQ(w.volume()->dims, (std::array<int, 3>{256, 256, 113}));
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_main_stanford_head.png")));
}

// A NRRD opens as the command line reads it: one volume in the browser, loaded with its geometry.
TEST(ImportDialog, ScansAndLoadsANrrd) {
    const std::filesystem::path file = std::filesystem::path(viewer_test::tempDir().toStdString()) / "head.nrrd";
    const Volume head = syntheticHead(64);
    writeNrrd(file, head);
    MainWindow w;
    w.setRenderSize(96);
    w.show();
    ImportDialog* d = w.showImport(QString::fromStdString(file.string()));
    int series = -1;
    QObject::connect(d, &ImportDialog::scanned, [&](int n) { series = n; });
    ASSERT_TRUE(waitFor([&] { return series >= 0; }));
    ASSERT_EQ(series, 1);
    EXPECT_EQ(d->table()->item(0, 0)->text(), "head.nrrd");
    EXPECT_EQ(d->table()->item(0, 1)->text(), "volume");
    bool opened = false;
    QObject::connect(&w, &MainWindow::volumeOpened, [&] { opened = true; });
    d->load(0);
    ASSERT_TRUE(waitFor([&] { return opened; })) << d->lastError().toStdString();
    ASSERT_TRUE(w.volume());
    EXPECT_EQ(w.volume()->dims, head.dims);
    EXPECT_EQ(w.volume()->hu, head.hu);
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_main_nrrd.png")));
}

TEST(ImportDialog, AMissingPathIsAMessage) {
    ImportDialog d;
    QString error;
    QObject::connect(&d, &ImportDialog::failed, [&](QString m) { error = m; });
    d.scan("/no/such/folder/for/hdrvr");
    ASSERT_TRUE(waitFor([&] { return !error.isEmpty(); }));
    EXPECT_TRUE(error.contains("/no/such/folder/for/hdrvr")) << error.toStdString();
}

TEST(ImportDialog, ATruncatedRawVolumeFailsToLoadWithAMessage) {
    const std::filesystem::path dir = viewer_test::tempDir().toStdString();
    const auto file = dir / "short.raw";
    std::ofstream(file, std::ios::binary) << std::string(1000, '\x01');  // 8×8×8 uint8 needs 512: too long
    ImportDialog d;
    int series = -1;
    QString error;
    QObject::connect(&d, &ImportDialog::scanned, [&](int n) { series = n; });
    QObject::connect(&d, &ImportDialog::failed, [&](QString m) { error = m; });
    d.scan(QString::fromStdString(file.string() + ":8x8x8:uint8"));
    ASSERT_TRUE(waitFor([&] { return series >= 0; }));
    ASSERT_EQ(series, 1);
    d.load(0);
    ASSERT_TRUE(waitFor([&] { return !error.isEmpty(); }));
    EXPECT_TRUE(error.contains("short.raw")) << error.toStdString();
}

TEST(ImportDialog, AFolderWithoutVolumesListsNothing) {
    const std::filesystem::path dir = viewer_test::tempDir().toStdString();
    std::ofstream(dir / "notes.txt") << "not DICOM";
    ImportDialog d;
    int series = -1;
    QObject::connect(&d, &ImportDialog::scanned, [&](int n) { series = n; });
    d.scan(QString::fromStdString(dir.string()));
    ASSERT_TRUE(waitFor([&] { return series >= 0; }));
    EXPECT_EQ(series, 0);
    ASSERT_TRUE(d.scanResult());
}

}  // namespace

#ifdef HDRVR_VIEWER_DICOM
namespace {

TEST(ImportDialogDicom, OpensTheSharedPhilipsSeriesAndPicksTheVolume) {
    const auto folder = kData / "ct_head_philips_mixed_series" / "dicom";
    if (!std::filesystem::exists(folder)) GTEST_SKIP() << "shared data " << folder << " absent";
    MainWindow w;
    w.resize(1400, 900);
    w.setRenderSize(96);
    w.show();
    ImportDialog* d = w.showImport(QString::fromStdString(folder.string()));
    int series = -1;
    QObject::connect(d, &ImportDialog::scanned, [&](int n) { series = n; });
    ASSERT_TRUE(waitFor([&] { return series >= 0; }, 120000));
    ASSERT_GE(series, 2) << "the folder mixes the axial series with a localizer and secondary captures";
    // The browser preselects the axial volume: 28 slices of 512 × 512.
    const int row = d->table()->currentRow();
    ASSERT_GE(row, 0);
    EXPECT_EQ(d->table()->item(row, 1)->text(), "volume");
    EXPECT_EQ(d->table()->item(row, 6)->text(), "28");
    EXPECT_EQ(d->table()->item(row, 2)->text(), "CT");
    d->resize(1000, 420);
    EXPECT_TRUE(d->grab().save(viewer_test::artifactPath("viewer_import_dialog_dicom.png")));
    const std::string patient = d->scanResult()->series[row].patientName;
    bool opened = false;
    QObject::connect(&w, &MainWindow::volumeOpened, [&] { opened = true; });
    d->load(row);
    ASSERT_TRUE(waitFor([&] { return opened; }, 120000)) << d->lastError().toStdString();
    EXPECT_EQ(w.volume()->dims, (std::array<int, 3>{512, 512, 28}));
    EXPECT_EQ(w.volume()->modality, "CT");
    // HU (the intercept applied): air near −1000, something denser than soft tissue (this phantom's
    // densest material is ~780 HU).
    const auto [lo, hi] = std::minmax_element(w.volume()->hu.begin(), w.volume()->hu.end());
    EXPECT_LT(*lo, -900);
    EXPECT_GT(*hi, 300);
    if (!patient.empty()) {
        EXPECT_FALSE(w.windowTitle().contains(QString::fromStdString(patient)));
    }
    ASSERT_TRUE(viewer_test::waitForFullRender(w, 120000));
    w.setOperator(Operator::MaxValue);
    ASSERT_TRUE(viewer_test::waitForFullRender(w, 120000));
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_main_philips_ct_mip.png")));
}

TEST(ImportDialogDicom, LoadingCanBeCancelled) {
    const auto folder = kData / "ct_head_philips_mixed_series" / "dicom";
    if (!std::filesystem::exists(folder)) GTEST_SKIP() << "shared data " << folder << " absent";
    ImportDialog d;
    int series = -1;
    QObject::connect(&d, &ImportDialog::scanned, [&](int n) { series = n; });
    d.scan(QString::fromStdString(folder.string()));
    ASSERT_TRUE(waitFor([&] { return series >= 0; }, 120000));
    QString error;
    bool loaded = false;
    QObject::connect(&d, &ImportDialog::failed, [&](QString m) { error = m; });
    QObject::connect(&d, &ImportDialog::loaded, [&](auto) { loaded = true; });
    d.load(d.table()->currentRow());
    d.cancel();  // before the loader's first progress report (decoding 28 slices takes far longer)
    ASSERT_TRUE(waitFor([&] { return loaded || !error.isEmpty(); }, 120000));
    EXPECT_FALSE(loaded);
    EXPECT_EQ(error, "Loading cancelled");
    EXPECT_FALSE(d.busy());
}

TEST(ImportDialogDicom, BrokenFilesAreSkippedWithTheirReason) {
    const auto folder = kData / "ct_head_philips_mixed_series" / "dicom";
    if (!std::filesystem::exists(folder)) GTEST_SKIP() << "shared data " << folder << " absent";
    // A truncated copy of a real slice and a file that is not DICOM at all.
    const std::filesystem::path dir = viewer_test::tempDir().toStdString();
    std::filesystem::path first;
    for (const auto& e : std::filesystem::directory_iterator(folder))
        if (first.empty() || e.path() < first) first = e.path();
    std::ifstream in(first, std::ios::binary);
    std::string bytes(2000, '\0');
    in.read(bytes.data(), std::streamsize(bytes.size()));
    std::ofstream(dir / "truncated.dcm", std::ios::binary) << bytes;
    std::ofstream(dir / "garbage.dcm", std::ios::binary) << std::string(4096, '\x7f');
    ImportDialog d;
    int series = -1;
    QObject::connect(&d, &ImportDialog::scanned, [&](int n) { series = n; });
    d.scan(QString::fromStdString(dir.string()));
    ASSERT_TRUE(waitFor([&] { return series >= 0; }));
    EXPECT_GE(d.scanResult()->skippedFiles, 1);
    // Whatever the scan made of the truncated slice, loading it gives a message, not a crash.
    QString error;
    bool loaded = false;
    QObject::connect(&d, &ImportDialog::failed, [&](QString m) { error = m; });
    QObject::connect(&d, &ImportDialog::loaded, [&](auto) { loaded = true; });
    for (int r = 0; r < series; ++r) {
        error.clear();
        loaded = false;
        d.load(r);
        ASSERT_TRUE(waitFor([&] { return loaded || !error.isEmpty(); }));
        EXPECT_FALSE(loaded) << "a 2000-byte slice cannot hold 512 × 512 pixels";
    }
}

TEST(ImportDialogDicom, TheDefaultVolumeIsTheBuiltInPhantomReadThroughTheImporter) {
    MainWindow w;
    w.resize(1400, 900);
    w.setRenderSize(256);
    w.show();
    w.openDefaultVolume();
    ASSERT_TRUE(w.volume());
    EXPECT_EQ(w.volume()->modality, "CT");
    EXPECT_GT(w.volume()->dims[2], 1);
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_main_phantom_dvr.png")));
}

}  // namespace
#endif
