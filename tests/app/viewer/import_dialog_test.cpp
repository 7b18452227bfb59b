// Import: scanning and loading off the GUI thread, with the browser filled in; broken input gives a
// message, never a crash.
#include "qt_test_env.h"

#include "app/viewer/import_dialog.h"
#include "app/viewer/main_window.h"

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
