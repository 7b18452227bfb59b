// `hdrvr pacs` end to end against an Orthanc the test starts (tests/support/orthanc_server.h), with a
// pacs.json of the test's own in $XDG_CONFIG_HOME: nodes listed, a credentials file others can read
// refused, send/echo/find/get/move by a configured name, the retrieved folders importing to a NRRD
// identical (sha256) to importing the original files, and the failures with their exit codes.
#include "hdr/io/image_io.h"
#include "support/dciodvfy.h"
#include "support/dicom_files.h"
#include "support/orthanc_server.h"
#include "support/run_cli.h"

#include <gtest/gtest.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sys/stat.h>

namespace {

namespace fs = std::filesystem;
using hdrvr::test::runHdrvr;

const std::string kGe = hdrvr::test::sharedData() + "/ct_head_ge_tilt_varspacing/dicom";

// XDG_CONFIG_HOME for the hdrvr processes the test starts, with hdrvr/pacs.json written there.
struct UserConfig {
    fs::path dir;
    explicit UserConfig(const std::string& name) : dir(hdrvr::test::freshTempDir(name)) {
        fs::create_directories(dir / "hdrvr");
        ::setenv("XDG_CONFIG_HOME", dir.c_str(), 1);
    }
    ~UserConfig() {
        ::unsetenv("XDG_CONFIG_HOME");
        fs::remove_all(dir);
    }
    void write(const std::string& text) const { std::ofstream(dir / "hdrvr" / "pacs.json") << text; }
};

std::string fileSha256(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    return hdrvr::test::hexDigest(EVP_sha256(), bytes.data(), bytes.size());
}

// The sha256 of `hdrvr import DIR --series 0 --out F.nrrd`.
std::string importedSha256(const fs::path& dir, const fs::path& nrrd) {
    const auto run = runHdrvr("import " + dir.string() + " --series 0 --out " + nrrd.string() + " --quiet");
    EXPECT_EQ(run.code, 0) << run.err;
    return fileSha256(nrrd);
}

TEST(PacsCli, NodesListsTheConfiguredNodesAndRefusesACredentialsFileOthersCanRead) {
    const UserConfig config("pacs_nodes");
    config.write(R"({"ae_title": "READER1", "nodes": [{"name": "archive", "ae_title": "MAIN", "host": "127.0.0.1", "port": 104},
                    {"name": "web", "url": "https://127.0.0.1/dicom-web", "credentials": "web.credentials"}]})");
    const fs::path secret = config.dir / "hdrvr" / "web.credentials";
    std::ofstream(secret) << "user:password\n";
    ::chmod(secret.c_str(), 0600);
    const auto run = runHdrvr("pacs nodes --json");
    ASSERT_EQ(run.code, 0) << run.err;
    const auto j = nlohmann::json::parse(run.out);
    EXPECT_EQ(j.at("ae_title"), "READER1");
    ASSERT_EQ(j.at("nodes").size(), 2u);
    EXPECT_EQ(j.at("nodes")[0].at("name"), "archive");
    EXPECT_EQ(j.at("nodes")[0].at("port"), 104);
    EXPECT_EQ(j.at("nodes")[1].at("url"), "https://127.0.0.1/dicom-web");
    EXPECT_EQ(run.out.find("password"), std::string::npos) << "the secret itself is never shown";
    const auto text = runHdrvr("pacs nodes");
    EXPECT_NE(text.out.find("MAIN@127.0.0.1:104"), std::string::npos) << text.out;

    ::chmod(secret.c_str(), 0644);
    const auto open = runHdrvr("pacs nodes");
    EXPECT_EQ(open.code, 3);
    EXPECT_NE(open.err.find(secret.string()), std::string::npos) << open.err;
    EXPECT_NE(open.err.find("0644"), std::string::npos) << open.err;
}

TEST(PacsCli, SendFindGetAndMoveByAConfiguredNameGiveTheVolumeOfTheOriginalFiles) {
    const UserConfig config("pacs_e2e");
    const hdrvr::test::TempDir work("pacs-cli");
    const int scpPort = hdrvr::test::freeLoopbackPort();
    hdrvr::test::OrthancServer orthanc(work.path / "orthanc", "READER1", scpPort);
    config.write(R"({"ae_title": "READER1", "scp_port": )" + std::to_string(scpPort) +
                 R"(, "timeouts_s": {"connect": 5, "acse": 10, "dimse": 20},
                    "nodes": [{"name": "test-archive", "ae_title": "ORTHANC", "host": "127.0.0.1", "port": )" +
                 std::to_string(orthanc.dicomPort()) + "}]}");

    const auto sent = runHdrvr("pacs send test-archive " + kGe + " --json");
    ASSERT_EQ(sent.code, 0) << sent.err;
    EXPECT_EQ(nlohmann::json::parse(sent.out).at("sent"), 28);
    const auto [code, body] = orthanc.get("/statistics");
    ASSERT_EQ(code, 200);
    EXPECT_EQ(nlohmann::json::parse(body).at("CountInstances"), 28) << "Orthanc holds what hdrvr sent";

    const auto echo = runHdrvr("pacs echo test-archive");
    EXPECT_EQ(echo.code, 0) << echo.err;

    const auto find = runHdrvr("pacs find test-archive --modality CT --json");
    ASSERT_EQ(find.code, 0) << find.err;
    const auto studies = nlohmann::json::parse(find.out).at("studies");
    ASSERT_EQ(studies.size(), 1u) << find.out;
    const std::string study = studies[0].at("study_instance_uid");
    ASSERT_EQ(studies[0].at("series").size(), 1u);
    const auto& series = studies[0].at("series")[0];
    EXPECT_EQ(series.at("modality"), "CT");
    EXPECT_EQ(series.at("instances"), 28);
    EXPECT_FALSE(series.at("series_instance_uid").get<std::string>().empty());
    EXPECT_FALSE(studies[0].contains("patient_id")) << "PHI only with --show-phi";
    const auto phi = runHdrvr("pacs find test-archive --show-phi --json");
    ASSERT_EQ(phi.code, 0) << phi.err;
    EXPECT_TRUE(nlohmann::json::parse(phi.out).at("studies")[0].contains("patient_id"));
    const auto none = runHdrvr("pacs find test-archive --date 19000101-19001231 --json");
    ASSERT_EQ(none.code, 0) << none.err;
    EXPECT_TRUE(nlohmann::json::parse(none.out).at("studies").empty());

    const std::string direct = importedSha256(kGe, work.path / "direct.nrrd");
    const fs::path got = work.path / "get";
    const auto get = runHdrvr("pacs get test-archive --study " + study + " --out " + got.string() + " --json");
    ASSERT_EQ(get.code, 0) << get.err;
    const auto counts = nlohmann::json::parse(get.out);
    EXPECT_EQ(counts.at("expected"), 28);
    EXPECT_EQ(counts.at("received"), 28);
    EXPECT_EQ(counts.at("present"), 0);
    EXPECT_EQ(importedSha256(got, work.path / "get.nrrd"), direct) << "C-GET: the same NRRD as the original files";

    const fs::path moved = work.path / "move";
    const auto move = runHdrvr("pacs move test-archive --study " + study + " --series " +
                               series.at("series_instance_uid").get<std::string>() + " --out " + moved.string() + " --json");
    ASSERT_EQ(move.code, 0) << move.err;
    EXPECT_EQ(nlohmann::json::parse(move.out).at("received"), 28);
    EXPECT_EQ(importedSha256(moved, work.path / "move.nrrd"), direct) << "C-MOVE: the same NRRD as the original files";

    // Sent back, the same instances are stored again (Orthanc keeps one copy of each).
    const auto resend = runHdrvr("pacs send test-archive " + got.string() + " --json");
    EXPECT_EQ(resend.code, 0) << resend.err;

    // Orthanc does not know this calling AE title as a C-MOVE destination.
    const auto unknown = runHdrvr("pacs move test-archive --calling-aet STRANGER --study " + study + " --out " +
                                  (work.path / "stranger").string());
    EXPECT_EQ(unknown.code, 3);
    EXPECT_NE(unknown.err.find("test-archive"), std::string::npos) << unknown.err;
    EXPECT_NE(unknown.err.find("'STRANGER'"), std::string::npos) << unknown.err;
}

TEST(PacsCli, ADicomwebNodeSendsFindsAndGetsAsADimseOneDoes) {
    const UserConfig config("pacs_web");
    const hdrvr::test::TempDir work("pacs-cli-web");
    hdrvr::test::OrthancOptions options;
    options.dicomweb = true;
    options.user = "reader";
    options.password = "pw-of-the-reader";
    hdrvr::test::OrthancServer orthanc(work.path / "orthanc", "HDRVR", hdrvr::test::freeLoopbackPort(), options);
    const auto secret = [&](const char* name, const char* text) {
        const fs::path f = config.dir / "hdrvr" / name;
        std::ofstream(f) << text << "\n";
        ::chmod(f.c_str(), 0600);
    };
    secret("web.credentials", "reader:pw-of-the-reader");
    secret("wrong.credentials", "reader:not-the-password");
    config.write(R"({"timeouts_s": {"connect": 5, "acse": 10, "dimse": 20}, "nodes": [
                    {"name": "web", "url": ")" + orthanc.dicomwebUrl() + R"(", "credentials": "web.credentials"},
                    {"name": "wrong", "url": ")" + orthanc.dicomwebUrl() + R"(", "credentials": "wrong.credentials"}]})");

    const auto sent = runHdrvr("pacs send web " + kGe + " --json");
    ASSERT_EQ(sent.code, 0) << sent.err;
    EXPECT_EQ(nlohmann::json::parse(sent.out).at("sent"), 28);
    const auto echo = runHdrvr("pacs echo web");
    EXPECT_EQ(echo.code, 0) << echo.err;
    EXPECT_NE(echo.out.find("QIDO-RS"), std::string::npos) << echo.out;

    const auto find = runHdrvr("pacs find web --modality CT --json");
    ASSERT_EQ(find.code, 0) << find.err;
    const auto studies = nlohmann::json::parse(find.out).at("studies");
    ASSERT_EQ(studies.size(), 1u) << find.out;
    ASSERT_EQ(studies[0].at("series").size(), 1u);
    EXPECT_EQ(studies[0].at("series")[0].at("instances"), 28);
    EXPECT_EQ(studies[0].at("series")[0].at("modality"), "CT");
    EXPECT_FALSE(studies[0].contains("patient_id")) << "PHI only with --show-phi";
    const std::string study = studies[0].at("study_instance_uid");

    const fs::path got = work.path / "get";
    const auto get = runHdrvr("pacs get web --study " + study + " --out " + got.string() + " --json");
    ASSERT_EQ(get.code, 0) << get.err;
    EXPECT_EQ(nlohmann::json::parse(get.out).at("received"), 28);
    EXPECT_EQ(importedSha256(got, work.path / "get.nrrd"), importedSha256(kGe, work.path / "direct.nrrd"))
        << "WADO-RS: the same NRRD as the original files";

    const auto wrong = runHdrvr("pacs find wrong");
    EXPECT_EQ(wrong.code, 3) << "bad credentials: the node as configured is wrong, exit 3";
    EXPECT_NE(wrong.err.find("'wrong'"), std::string::npos) << wrong.err;
    EXPECT_NE(wrong.err.find("authentication failed"), std::string::npos) << wrong.err;
    EXPECT_EQ(wrong.err.find("not-the-password"), std::string::npos) << wrong.err;
    const auto unknown = runHdrvr("pacs get web --study 1.2.3.4 --out " + (work.path / "unknown").string());
    EXPECT_EQ(unknown.code, 3) << unknown.err;
    EXPECT_NE(unknown.err.find("1.2.3.4"), std::string::npos) << unknown.err;
    const auto move = runHdrvr("pacs move web --study " + study + " --out " + (work.path / "move").string());
    EXPECT_EQ(move.code, 3);
    EXPECT_NE(move.err.find("DIMSE only"), std::string::npos) << move.err;
}

TEST(PacsCli, AWrongAeTitleAClosedPortAndBadArgumentsHaveTheirExitCodes) {
    const UserConfig config("pacs_fail");
    const hdrvr::test::TempDir work("pacs-cli-fail");
    const hdrvr::test::ClosedLoopbackPort closedPort;
    hdrvr::test::OrthancServer orthanc(work.path / "orthanc", "HDRVR", closedPort.port());
    const int closed = closedPort.port();
    config.write(R"({"nodes": [{"name": "wrong-title", "ae_title": "NOT_ORTHANC", "host": "127.0.0.1", "port": )" +
                 std::to_string(orthanc.dicomPort()) + R"(},
                    {"name": "gone", "ae_title": "ORTHANC", "host": "127.0.0.1", "port": )" + std::to_string(closed) + "}]}");

    const auto wrong = runHdrvr("pacs echo wrong-title");
    EXPECT_EQ(wrong.code, 3) << "a rejected association is a wrong node: exit 3";
    EXPECT_NE(wrong.err.find("'wrong-title'"), std::string::npos) << wrong.err;
    EXPECT_NE(wrong.err.find("rejected"), std::string::npos) << wrong.err;
    EXPECT_EQ(runHdrvr("pacs find wrong-title").code, 3);

    const auto gone = runHdrvr("pacs echo gone --timeout 2");
    EXPECT_EQ(gone.code, 6) << "an unreachable node: exit 6";
    EXPECT_NE(gone.err.find("'gone'"), std::string::npos) << gone.err;
    EXPECT_NE(gone.err.find("127.0.0.1:" + std::to_string(closed)), std::string::npos) << gone.err;

    const auto inlineOk = runHdrvr("pacs echo " + orthanc.node());
    EXPECT_EQ(inlineOk.code, 0) << inlineOk.err;

    const auto unknown = runHdrvr("pacs echo no-such-node");
    EXPECT_EQ(unknown.code, 3);
    EXPECT_NE(unknown.err.find("wrong-title"), std::string::npos) << "the configured names are listed: " << unknown.err;
    EXPECT_EQ(runHdrvr("pacs find " + orthanc.node() + " --date 2024-01-01").code, 3);
    EXPECT_EQ(runHdrvr("pacs get " + orthanc.node() + " --study ../../etc --out " + (work.path / "x").string()).code, 3);
    EXPECT_EQ(runHdrvr("pacs get " + orthanc.node() + " --out " + (work.path / "x").string()).code, 2) << "--study is required";
    EXPECT_EQ(runHdrvr("pacs send " + orthanc.node() + " " + (work.path / "missing").string()).code, 3);
}

std::string attribute(DcmDataset* ds, const DcmTagKey& tag) {
    OFString v;
    ds->findAndGetOFStringArray(tag, v);
    return v.c_str();
}

// `hdrvr render SOURCE --dicom-sc`: a valid SC in the source's study, a new series, its pixels the
// 0-stop preview PNG's grey in R, G and B; sent to the archive, it is found there as a new series
// of one instance in the same study.
TEST(PacsCli, ARenderAsSecondaryCaptureIsInTheSourceStudyAndReadsBackFromTheArchive) {
    ASSERT_TRUE(fs::exists(HDRVR_DCIODVFY)) << "'" << HDRVR_DCIODVFY << "' not found: install dicom3tools";
    const UserConfig config("pacs_sc");
    const hdrvr::test::TempDir work("pacs-cli-sc");
    hdrvr::test::OrthancServer orthanc(work.path / "orthanc", "HDRVR", hdrvr::test::freeLoopbackPort());
    const fs::path phantom = work.path / "phantom";
    ASSERT_EQ(runHdrvr("phantom --out " + phantom.string() + " --size 32 --slices 8").code, 0);
    const struct {
        std::string name, source;
    } sources[] = {{"CT head", kGe}, {"phantom", phantom.string()}};
    for (const auto& src : sources) {
        SCOPED_TRACE(src.name);
        const fs::path out = work.path / (src.name + "-render"), sc = work.path / (src.name + ".dcm");
        const auto r = runHdrvr("render '" + src.source + "' --operator max-value --tf ramp --profile lcd-desktop-300 --size 48x40 --out '" +
                                out.string() + "' --dicom-sc '" + sc.string() + "'");
        ASSERT_EQ(r.code, 0) << r.err;
        DcmFileFormat ff, original;
        ASSERT_TRUE(ff.loadFile(sc.c_str()).good());
        fs::path originalFile;
        for (const auto& e : fs::recursive_directory_iterator(src.source))
            if (e.is_regular_file() && original.loadFile(e.path().c_str()).good()) {
                originalFile = e.path();
                break;
            }
        // dciodvfy finds nothing of the capture's own making: what it reports, it reports of the
        // source's copied patient and study attributes too (the de-identified CT head's empty
        // DeidentificationMethod, its "<REMOVED>" name); the phantom's capture has no finding at all.
        const auto sourceFindings = hdrvr::test::dciodvfyFindings(originalFile, "CTImage");
        for (const std::string& f : hdrvr::test::dciodvfyFindings(sc, "SCImage"))
            EXPECT_NE(std::find(sourceFindings.begin(), sourceFindings.end(), f), sourceFindings.end())
                << "dciodvfy on " << sc << ": " << f;
        if (src.name == "phantom") {
            EXPECT_EQ(hdrvr::test::dciodvfyFindings(sc, "SCImage"), std::vector<std::string>{});
        }
        DcmDataset* ds = ff.getDataset();
        DcmDataset* o = original.getDataset();
        EXPECT_EQ(attribute(ds, DCM_StudyInstanceUID), attribute(o, DCM_StudyInstanceUID));
        EXPECT_NE(attribute(ds, DCM_SeriesInstanceUID), attribute(o, DCM_SeriesInstanceUID));
        EXPECT_EQ(attribute(ds, DCM_SeriesDescription), "hdrvr max-value ramp lcd-desktop-300 " +
                                                             std::to_string(nlohmann::json::parse(std::ifstream(out / "report.json"))
                                                                                .at("render").at("jnd_steps").get<int>()) +
                                                             "JND +0EV");
        const hdrvr::PngImage png = hdrvr::readPng(out / "preview_+0stops.png");
        ASSERT_EQ(png.channels, 1);
        EXPECT_EQ(attribute(ds, DCM_Columns), std::to_string(png.width));
        EXPECT_EQ(attribute(ds, DCM_Rows), std::to_string(png.height));
        const Uint8* px = nullptr;
        unsigned long n = 0;
        ASSERT_TRUE(ds->findAndGetUint8Array(DCM_PixelData, px, &n).good());
        ASSERT_GE(n, png.samples.size() * 3);
        size_t differ = 0;
        for (size_t i = 0; i < png.samples.size(); ++i)
            for (int c = 0; c < 3; ++c) differ += px[3 * i + c] != png.samples[i];
        EXPECT_EQ(differ, 0u) << "the capture's pixels are the preview PNG's";

        const auto sent = runHdrvr("pacs send " + orthanc.node() + " '" + sc.string() + "' --json");
        ASSERT_EQ(sent.code, 0) << sent.err;
        EXPECT_EQ(nlohmann::json::parse(sent.out).at("sent"), 1);
        const auto found = runHdrvr("pacs find " + orthanc.node() + " --study " + attribute(ds, DCM_StudyInstanceUID) + " --json");
        ASSERT_EQ(found.code, 0) << found.err;
        const auto studies = nlohmann::json::parse(found.out).at("studies");
        ASSERT_EQ(studies.size(), 1u) << found.out;
        bool seen = false;
        for (const auto& series : studies[0].at("series"))
            if (series.at("series_instance_uid") == attribute(ds, DCM_SeriesInstanceUID)) {
                seen = true;
                EXPECT_EQ(series.at("modality"), "OT");
                EXPECT_EQ(series.at("instances"), 1);
            }
        EXPECT_TRUE(seen) << "the new series is in the source's study: " << found.out;
    }
    // A source without a study is refused before any work, naming the option.
    const auto raw = runHdrvr("render --size 16x16 --out " + (work.path / "x").string() + " --dicom-sc " + (work.path / "x.dcm").string());
    EXPECT_EQ(raw.code, 3);
    EXPECT_NE(raw.err.find("--dicom-sc"), std::string::npos) << raw.err;
    EXPECT_FALSE(fs::exists(work.path / "x.dcm"));
}

}  // namespace
