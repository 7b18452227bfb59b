// DIMSE against a real archive: an Orthanc started by the test (tests/support/orthanc_server.h),
// filled by hdrvr's own C-STORE with shared CT series. Find returns the study and series; C-GET
// and C-MOVE give folders whose volume is identical to loading the original files; a wrong AE
// title, a closed port and a silent peer fail with their error types, naming the node; an archive
// killed mid-retrieve leaves only complete instances, and the retrieve run again fetches the rest.
#include "dicom/net/dimse_client.h"

#include "core/error.h"
#include "support/dicom_files.h"
#include "support/orthanc_server.h"
#include "support/retrieved_folder.h"
#include "support/test_certificates.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <gtest/gtest.h>

#include <chrono>

namespace {

namespace fs = std::filesystem;
using namespace hdrvr::dicom::net;
using hdrvr::test::OrthancServer;
using hdrvr::test::TempDir;
using hdrvr::test::tagOf;
using hdrvr::test::ctVolumeOf;

const fs::path kGe = fs::path(hdrvr::test::sharedData()) / "ct_head_ge_tilt_varspacing" / "dicom";
const fs::path kJpegLs = fs::path(hdrvr::test::sharedData()) / "ct_head_philips_compressed_derived" / "jpegls_lossless_1.2.840.10008.1.2.4.80";
const fs::path kMixed = fs::path(hdrvr::test::sharedData()) / "ct_head_philips_mixed_series" / "dicom";

fs::path firstFile(const fs::path& dir) { return hdrvr::test::filesIn(dir).at(0); }

std::vector<std::string> entries(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

class DimseClient : public ::testing::Test {
protected:
    TempDir dir{"dimse-client"};
    int scpPort = hdrvr::test::freeLoopbackPort();
    OrthancServer orthanc{dir.path / "orthanc", "HDRVR", scpPort};
    PacsNode node = resolveNode(PacsConfig{}, orthanc.node());
    DimseSettings settings = [this] {
        DimseSettings s;
        s.scpPort = scpPort;
        s.timeouts = {5, 10, 20};
        return s;
    }();

    std::string store(const fs::path& folder, std::int64_t expected) {
        const SendResult sent = sendFiles(node, settings, {folder});
        EXPECT_EQ(sent.sent, expected);
        EXPECT_EQ(sent.failed, 0);
        return tagOf(firstFile(folder), DCM_StudyInstanceUID);
    }
    int orthancInstances() const {
        const auto [code, body] = orthanc.get("/statistics");
        EXPECT_EQ(code, 200);
        const auto j = nlohmann::json::parse(body);
        return j.at("CountInstances").get<int>();
    }
};

TEST_F(DimseClient, SendsFindsAndRetrievesByGetAndMoveTheSameVolume) {
    const std::string study = store(kGe, 28);
    EXPECT_EQ(orthancInstances(), 28) << "Orthanc holds what hdrvr sent";
    echo(node, settings);

    StudyQuery q;
    q.modality = "CT";
    const FindResult found = findStudies(node, settings, q, true);
    ASSERT_EQ(found.studies.size(), 1u);
    EXPECT_FALSE(found.truncated);
    const StudyMatch& s = found.studies[0];
    EXPECT_EQ(s.studyInstanceUid, study);
    EXPECT_EQ(s.instances, 28);
    ASSERT_EQ(s.series.size(), 1u);
    EXPECT_EQ(s.series[0].seriesInstanceUid, tagOf(firstFile(kGe), DCM_SeriesInstanceUID));
    EXPECT_EQ(s.series[0].modality, "CT");
    EXPECT_EQ(s.series[0].instances, 28);
    q.modality = "MR";
    EXPECT_TRUE(findStudies(node, settings, q, true).studies.empty()) << "no MR study";
    q = {};
    q.dateFrom = "19000101";
    q.dateTo = "19000102";
    EXPECT_TRUE(findStudies(node, settings, q, false).studies.empty()) << "no study in 1900";

    const std::vector<float> direct = ctVolumeOf(kGe);
    ASSERT_FALSE(direct.empty());
    const fs::path got = dir.path / "get";
    const RetrieveResult g = getStudy(node, settings, study, "", got);
    EXPECT_EQ(g.expected, 28);
    EXPECT_EQ(g.received, 28);
    EXPECT_EQ(g.present, 0);
    EXPECT_EQ(entries(got).size(), 28u);
    EXPECT_TRUE(ctVolumeOf(got) == direct) << "C-GET gives the voxels of the original files";

    const fs::path moved = dir.path / "move";
    const RetrieveResult m = moveStudy(node, settings, study, s.series[0].seriesInstanceUid, moved);
    EXPECT_EQ(m.received, 28);
    EXPECT_TRUE(ctVolumeOf(moved) == direct) << "C-MOVE gives the voxels of the original files";

    // A second retrieve into a complete folder asks for nothing.
    const RetrieveResult again = getStudy(node, settings, study, "", got);
    EXPECT_EQ(again.present, 28);
    EXPECT_EQ(again.received, 0);
}

TEST_F(DimseClient, ACompressedSeriesComesInItsOwnTransferSyntax) {
    const std::string study = store(kJpegLs, 28);
    const fs::path got = dir.path / "get";
    EXPECT_EQ(getStudy(node, settings, study, "", got).received, 28);
    EXPECT_EQ(tagOf(firstFile(got), DCM_TransferSyntaxUID, true), UID_JPEGLSLosslessTransferSyntax)
        << "JPEG-LS was proposed, so Orthanc sends what it holds without transcoding";
    EXPECT_TRUE(ctVolumeOf(got) == ctVolumeOf(kJpegLs));
}

TEST_F(DimseClient, AnArchiveKilledMidRetrieveLeavesOnlyCompleteInstancesAndTheRerunFetchesTheRest) {
    const std::string study = store(kGe, 28);
    const fs::path got = dir.path / "get";
    std::int64_t seen = 0;
    const auto killAtFive = [&](const hdrvr::ProgressReport& r) {
        seen = r.done;
        if (r.done == 5) orthanc.kill();
        return true;
    };
    try {
        getStudy(node, settings, study, "", got, killAtFive);
        FAIL() << "the retrieve went on without the archive";
    } catch (const hdrvr::NetworkError& e) {
        EXPECT_NE(std::string(e.what()).find(node.name), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("C-GET"), std::string::npos) << e.what();
    }
    EXPECT_EQ(seen, 5);
    const auto left = entries(got);
    EXPECT_EQ(left.size(), 5u) << "only the five complete instances, no temporary file";
    for (const auto& name : left) {
        EXPECT_EQ(name.front() != '.' && name.size() > 4 && name.substr(name.size() - 4) == ".dcm", true) << name;
        EXPECT_EQ(tagOf(got / name, DCM_SOPInstanceUID) + ".dcm", name) << "a complete, readable instance";
    }
    orthanc.start();
    const RetrieveResult rerun = getStudy(node, settings, study, "", got);
    EXPECT_EQ(rerun.present, 5);
    EXPECT_EQ(rerun.received, 23) << "the complete instances are not fetched again";
    EXPECT_TRUE(ctVolumeOf(got) == ctVolumeOf(kGe));
}

TEST_F(DimseClient, ACancelledGetOrMoveThrowsCancelledAndLeavesOnlyCompleteInstances) {
    const std::string study = store(kGe, 28);
    const auto cancelAtThree = [](const hdrvr::ProgressReport& r) { return r.done < 3; };
    for (const bool move : {false, true}) {
        const fs::path out = dir.path / (move ? "move" : "get");
        EXPECT_THROW(move ? moveStudy(node, settings, study, "", out, cancelAtThree) : getStudy(node, settings, study, "", out, cancelAtThree),
                     hdrvr::Cancelled)
            << (move ? "C-MOVE" : "C-GET");
        const auto left = entries(out);
        EXPECT_EQ(left.size(), 3u) << (move ? "C-MOVE" : "C-GET") << ": the three complete instances, no temporary file";
        for (const auto& name : left) EXPECT_EQ(tagOf(out / name, DCM_SOPInstanceUID) + ".dcm", name);
    }
    echo(node, settings);  // the archive is well after the cancels
    const RetrieveResult rest = moveStudy(node, settings, study, "", dir.path / "move");
    EXPECT_EQ(rest.present, 3);
    EXPECT_EQ(rest.received, 25);
}

TEST_F(DimseClient, AWrongAeTitleIsARejectedAssociationNamingTheNode) {
    PacsNode wrong = node;
    wrong.name = "wrong-title";
    wrong.aeTitle = "NOT_ORTHANC";
    try {
        echo(wrong, settings);
        FAIL() << "Orthanc accepted a wrong called AE title";
    } catch (const hdrvr::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("'wrong-title'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("rejected"), std::string::npos) << e.what();
    }
    EXPECT_THROW(findStudies(wrong, settings, {}, true), hdrvr::InputError);
}

TEST_F(DimseClient, AFindBeyondItsBoundIsCancelledAndMarkedTruncated) {
    store(kGe, 28);
    store(kMixed, 35);
    EXPECT_EQ(findStudies(node, settings, {}, false).studies.size(), 2u);
    const FindResult one = findStudies(node, settings, {}, false, 1);
    EXPECT_EQ(one.studies.size(), 1u);
    EXPECT_TRUE(one.truncated);
    echo(node, settings);  // the archive is still well after the cancel
}

TEST(DimseClientTls, EchoSendAndGetOverTlsVerifyTheArchiveAgainstTheCa) {
    const TempDir dir{"dimse-tls"};
    const hdrvr::test::TestCertificates certs(dir.path / "certs");
    hdrvr::test::OrthancOptions o;
    o.dicomTlsCertificate = certs.serverCertificate.string();
    o.dicomTlsKey = certs.serverKey.string();
    o.dicomTlsTrusted = certs.caFile.string();  // Orthanc asks for our certificate and verifies it
    OrthancServer orthanc{dir.path / "orthanc", "HDRVR", hdrvr::test::freeLoopbackPort(), o};
    PacsNode node = resolveNode(PacsConfig{}, orthanc.node());
    node.name = "secure";
    DimseSettings settings;
    settings.timeouts = {5, 10, 20};
    node.tls = PacsTls{certs.caFile, certs.clientCertificate, certs.clientKey};
    echo(node, settings);
    EXPECT_EQ(sendFiles(node, settings, {kGe}).sent, 28);
    const std::string study = tagOf(firstFile(kGe), DCM_StudyInstanceUID);
    const fs::path got = dir.path / "get";
    EXPECT_EQ(getStudy(node, settings, study, "", got).received, 28);
    EXPECT_TRUE(ctVolumeOf(got) == ctVolumeOf(kGe)) << "C-GET over TLS gives the voxels of the original files";
    EXPECT_THROW(moveStudy(node, settings, study, "", dir.path / "move"), hdrvr::InputError) << "C-MOVE would come back in clear";

    PacsNode wrongCa = node;
    wrongCa.tls->caFile = certs.otherCaFile;
    for (const bool get : {false, true}) {
        try {
            get ? (void)getStudy(wrongCa, settings, study, "", dir.path / "wrong") : echo(wrongCa, settings);
            FAIL() << "an archive certificate from another CA was accepted";
        } catch (const hdrvr::InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find("'secure'"), std::string::npos) << msg;
            EXPECT_NE(msg.find("certificate"), std::string::npos) << msg;
            EXPECT_NE(msg.find(certs.otherCaFile.string()), std::string::npos) << msg;
        }
    }
    PacsNode plain = node;
    plain.tls.reset();
    EXPECT_THROW(echo(plain, settings), hdrvr::Error) << "the archive speaks TLS only";
}

TEST(DimseClientNetwork, AClosedPortAndASilentPeerFailAsNetworkErrors) {
    DimseSettings settings;
    settings.timeouts = {1, 1, 1};
    const hdrvr::test::ClosedLoopbackPort closedPort;
    const PacsNode closed = resolveNode(PacsConfig{}, "ANY@127.0.0.1:" + std::to_string(closedPort.port()));
    try {
        echo(closed, settings);
        FAIL() << "a closed port answered";
    } catch (const hdrvr::NetworkError& e) {
        EXPECT_NE(std::string(e.what()).find(closed.name), std::string::npos) << e.what();
    }
    // A peer that takes the connection (the kernel's listen backlog) and never answers: the ACSE
    // timeout of 1 s ends the wait; the default (30 s) would far exceed the bound below.
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(s, 4), 0);
    ASSERT_EQ(::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len), 0);
    const PacsNode silent = resolveNode(PacsConfig{}, "ANY@127.0.0.1:" + std::to_string(ntohs(a.sin_port)));
    const auto start = std::chrono::steady_clock::now();
    EXPECT_THROW(echo(silent, settings), hdrvr::NetworkError);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(15));
    ::close(s);
}

}  // namespace
