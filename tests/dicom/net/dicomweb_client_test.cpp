// DICOMweb against a real archive: an Orthanc with Debian's DICOMweb plugin, started by the test
// (tests/support/orthanc_server.h) and filled by hdrvr's own STOW-RS. QIDO-RS finds the study and
// series; WADO-RS gives a folder whose volume is identical to loading the original files, in the
// transfer syntax the archive holds, and a partial folder is completed by fetching only what is
// missing. Bad credentials, an unknown study, https with the right and a wrong CA; and, from a tiny
// loopback server (tests/support/loopback_http_server.h), a 500, a truncated multipart answer and a
// server that never answers — each its error type, naming the node, nothing half-written.
#include "dicom/net/dicomweb_client.h"

#include "core/error.h"
#include "support/dicom_files.h"
#include "support/loopback_http_server.h"
#include "support/orthanc_server.h"
#include "support/retrieved_folder.h"
#include "support/test_certificates.h"

#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <sys/stat.h>

namespace {

namespace fs = std::filesystem;
using namespace hdrvr::dicom::net;
using hdrvr::test::OrthancOptions;
using hdrvr::test::OrthancServer;
using hdrvr::test::TempDir;
using hdrvr::test::filesIn;
using hdrvr::test::tagOf;
using hdrvr::test::ctVolumeOf;

const fs::path kGe = fs::path(hdrvr::test::sharedData()) / "ct_head_ge_tilt_varspacing" / "dicom";
const fs::path kJpegLs = fs::path(hdrvr::test::sharedData()) / "ct_head_philips_compressed_derived" / "jpegls_lossless_1.2.840.10008.1.2.4.80";

PacsNode webNode(const std::string& url, const std::string& name = "web") {
    PacsNode n;
    n.name = name;
    n.url = url;
    return n;
}

fs::path secretFile(const fs::path& file, const std::string& text) {
    std::ofstream(file) << text << "\n";
    ::chmod(file.c_str(), 0600);
    return file;
}

const PacsTimeouts kTimeouts{5, 10, 20};

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(no error)";
}

class DicomwebClient : public ::testing::Test {
protected:
    TempDir dir{"dicomweb-client"};
    OrthancServer orthanc{dir.path / "orthanc", "HDRVR", hdrvr::test::freeLoopbackPort(), [] {
                              OrthancOptions o;
                              o.dicomweb = true;
                              return o;
                          }()};
    PacsNode node = webNode(orthanc.dicomwebUrl());

    std::string store(const fs::path& folder, std::int64_t expected) {
        const SendResult sent = dicomweb::sendFiles(node, kTimeouts, {folder});
        EXPECT_EQ(sent.sent, expected);
        EXPECT_EQ(sent.failed, 0) << (sent.failures.empty() ? "" : sent.failures.front());
        return tagOf(filesIn(folder).at(0), DCM_StudyInstanceUID);
    }
};

TEST_F(DicomwebClient, StowsFindsAndRetrievesTheSameVolumeAndResumesAPartialFolder) {
    const std::string study = store(kGe, 28);
    const auto [code, stats] = orthanc.get("/statistics");
    ASSERT_EQ(code, 200);
    EXPECT_EQ(nlohmann::json::parse(stats).at("CountInstances"), 28) << "Orthanc holds what STOW-RS sent";
    dicomweb::echo(node, kTimeouts);

    StudyQuery q;
    q.modality = "CT";
    const FindResult found = dicomweb::findStudies(node, kTimeouts, q, true);
    ASSERT_EQ(found.studies.size(), 1u);
    EXPECT_FALSE(found.truncated);
    const StudyMatch& s = found.studies[0];
    EXPECT_EQ(s.studyInstanceUid, study);
    EXPECT_EQ(s.instances, 28);
    ASSERT_EQ(s.series.size(), 1u);
    const std::string series = tagOf(filesIn(kGe).at(0), DCM_SeriesInstanceUID);
    EXPECT_EQ(s.series[0].seriesInstanceUid, series);
    EXPECT_EQ(s.series[0].modality, "CT");
    EXPECT_EQ(s.series[0].instances, 28);
    q.modality = "MR";
    EXPECT_TRUE(dicomweb::findStudies(node, kTimeouts, q, false).studies.empty()) << "no MR study";
    q = {};
    q.dateFrom = "19000101";
    q.dateTo = "19000102";
    EXPECT_TRUE(dicomweb::findStudies(node, kTimeouts, q, false).studies.empty()) << "no study in 1900";

    const std::vector<float> direct = ctVolumeOf(kGe);
    ASSERT_FALSE(direct.empty());
    const fs::path got = dir.path / "get";
    const RetrieveResult g = dicomweb::retrieve(node, kTimeouts, study, "", got);
    EXPECT_EQ(g.expected, 28);
    EXPECT_EQ(g.received, 28);
    EXPECT_EQ(g.present, 0);
    const auto files = filesIn(got);
    ASSERT_EQ(files.size(), 28u);
    for (const fs::path& f : files) EXPECT_EQ(tagOf(f, DCM_SOPInstanceUID) + ".dcm", f.filename().string()) << "named as by C-GET";
    EXPECT_TRUE(ctVolumeOf(got) == direct) << "WADO-RS gives the voxels of the original files";

    // A partial folder (10 instances removed): only those 10 are fetched, one request each.
    for (size_t i = 0; i < 10; ++i) fs::remove(files[i * 2]);
    const RetrieveResult rest = dicomweb::retrieve(node, kTimeouts, study, series, got);
    EXPECT_EQ(rest.present, 18);
    EXPECT_EQ(rest.received, 10);
    EXPECT_EQ(filesIn(got).size(), 28u);
    EXPECT_TRUE(ctVolumeOf(got) == direct);
    const RetrieveResult none = dicomweb::retrieve(node, kTimeouts, study, "", got);
    EXPECT_EQ(none.present, 28);
    EXPECT_EQ(none.received, 0);

    // The DIMSE entry points serve a DICOMweb node alike.
    DimseSettings settings;
    settings.timeouts = kTimeouts;
    EXPECT_EQ(findStudies(node, settings, {}, false).studies.size(), 1u);
    EXPECT_EQ(getStudy(node, settings, study, "", dir.path / "get2").received, 28);
    EXPECT_THROW(moveStudy(node, settings, study, "", dir.path / "move"), hdrvr::InputError);
}

TEST_F(DicomwebClient, ACompressedSeriesComesInItsOwnTransferSyntax) {
    const std::string study = store(kJpegLs, 28);
    const fs::path got = dir.path / "get";
    EXPECT_EQ(dicomweb::retrieve(node, kTimeouts, study, "", got).received, 28);
    EXPECT_EQ(tagOf(filesIn(got).at(0), DCM_TransferSyntaxUID, true), UID_JPEGLSLosslessTransferSyntax)
        << "transfer-syntax=* was asked for, so Orthanc sends what it holds";
    EXPECT_TRUE(ctVolumeOf(got) == ctVolumeOf(kJpegLs));
}

TEST_F(DicomwebClient, AnUnknownStudyIsAnInputErrorNamingTheNodeAndTheStudy) {
    store(kGe, 28);
    const fs::path out = dir.path / "unknown";
    const std::string msg = messageOf([&] { dicomweb::retrieve(node, kTimeouts, "1.2.3.4.5", "", out); });
    EXPECT_NE(msg.find("node 'web'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1.2.3.4.5"), std::string::npos) << msg;
    EXPECT_THROW(dicomweb::retrieve(node, kTimeouts, "1.2.3.4.5", "", out), hdrvr::InputError);
    EXPECT_THROW(dicomweb::retrieve(node, kTimeouts, "1.2.3.4.5", "6.7.8", out), hdrvr::InputError);
    EXPECT_TRUE(filesIn(out).empty());
    // A wrong base URL: Orthanc answers 404.
    const std::string wrong = messageOf([&] { dicomweb::echo(webNode(orthanc.dicomwebUrl() + "-not"), kTimeouts); });
    EXPECT_NE(wrong.find("HTTP 404"), std::string::npos) << wrong;
}

TEST(DicomwebAuthentication, RightCredentialsPassAndWrongOnesFailWithoutShowingThem) {
    TempDir dir{"dicomweb-auth"};
    OrthancOptions o;
    o.dicomweb = true;
    o.user = "reader";
    o.password = "s3cret-right";
    OrthancServer orthanc{dir.path / "orthanc", "HDRVR", hdrvr::test::freeLoopbackPort(), o};
    PacsNode node = webNode(orthanc.dicomwebUrl(), "guarded");
    node.credentials = secretFile(dir.path / "right.credentials", "reader:s3cret-right");
    dicomweb::echo(node, kTimeouts);
    EXPECT_TRUE(dicomweb::findStudies(node, kTimeouts, {}, true).studies.empty());

    node.credentials = secretFile(dir.path / "wrong.credentials", "reader:s3cret-wrong");
    try {
        dicomweb::echo(node, kTimeouts);
        FAIL() << "a wrong password was accepted";
    } catch (const hdrvr::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("node 'guarded'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("HTTP 401"), std::string::npos) << msg;
        EXPECT_NE(msg.find("authentication failed"), std::string::npos) << msg;
        EXPECT_EQ(msg.find("s3cret"), std::string::npos) << "the secret is never shown: " << msg;
    }
    node.credentials.clear();
    EXPECT_THROW(dicomweb::echo(node, kTimeouts), hdrvr::InputError) << "no credentials at all";
    node.credentials = secretFile(dir.path / "garbled.credentials", "no colon here");
    const std::string garbled = messageOf([&] { dicomweb::echo(node, kTimeouts); });
    EXPECT_NE(garbled.find("neither"), std::string::npos) << garbled;
    EXPECT_EQ(garbled.find("no colon here"), std::string::npos) << garbled;
}

TEST(DicomwebAuthentication, ABearerTokenGoesInTheAuthorizationHeader) {
    TempDir dir{"dicomweb-bearer"};
    hdrvr::test::LoopbackHttpServer server([](const std::string&) {
        return hdrvr::test::LoopbackHttpServer::Answer{"HTTP/1.1 200 OK\r\nContent-Type: application/dicom+json\r\nContent-Length: 2\r\n\r\n[]"};
    });
    PacsNode node = webNode(server.url() + "/dicom-web", "token");
    node.credentials = secretFile(dir.path / "token.credentials", "Bearer abc.DEF-123");
    dicomweb::echo(node, kTimeouts);
    const auto requests = server.requests();
    ASSERT_EQ(requests.size(), 1u);
    EXPECT_EQ(requests[0].rfind("GET /dicom-web/studies?limit=1&offset=0 HTTP/1.1\r\n", 0), 0u) << requests[0];
    EXPECT_NE(requests[0].find("\r\nAuthorization: Bearer abc.DEF-123"), std::string::npos) << requests[0];
    EXPECT_NE(requests[0].find("\r\nAccept: application/dicom+json"), std::string::npos) << requests[0];
}

// A QIDO answer listing one instance, and whatever `wado` answers to the retrieve; over https with
// `certificate` and `key`.
hdrvr::test::LoopbackHttpServer fakeArchive(const std::string& wado, const std::string& certificate = {}, const std::string& key = {}) {
    return hdrvr::test::LoopbackHttpServer(
        [wado](const std::string& head) {
            if (head.find("/series?") != std::string::npos) {  // one series of one instance
                const std::string body = R"([{"0020000E": {"vr": "UI", "Value": ["1.2.3"]}, "00201209": {"vr": "IS", "Value": [1]}}])";
                return hdrvr::test::LoopbackHttpServer::Answer{"HTTP/1.1 200 OK\r\nContent-Type: application/dicom+json\r\nContent-Length: " +
                                                               std::to_string(body.size()) + "\r\n\r\n" + body};
            }
            if (head.find("/instances?") != std::string::npos || head.find("/studies?") != std::string::npos) {
                const std::string body = R"([{"00080018": {"vr": "UI", "Value": ["1.2.3.4"]}}])";
                return hdrvr::test::LoopbackHttpServer::Answer{"HTTP/1.1 200 OK\r\nContent-Type: application/dicom+json\r\nContent-Length: " +
                                                               std::to_string(body.size()) + "\r\n\r\n" + body};
            }
            return hdrvr::test::LoopbackHttpServer::Answer{wado};
        },
        certificate, key);
}

// Debian 12's Orthanc 1.10.1 crashes (its civetweb web server) on the first HTTPS request, so the
// https side is tested against the loopback server with certificates of the test's own CA.
TEST(DicomwebTls, HttpsVerifiesTheServerAgainstTheSiteCaAndNamesTheCertificateProblem) {
    TempDir dir{"dicomweb-https"};
    const hdrvr::test::TestCertificates certs(dir.path / "certs");
    std::ifstream in(filesIn(kGe).at(0), std::ios::binary);
    const std::string instance((std::istreambuf_iterator<char>(in)), {});
    auto server = fakeArchive("HTTP/1.1 200 OK\r\nContent-Type: multipart/related; type=\"application/dicom\"; boundary=B\r\n\r\n"
                              "--B\r\nContent-Type: application/dicom\r\n\r\n" + instance + "\r\n--B--\r\n",
                              certs.serverCertificate.string(), certs.serverKey.string());
    PacsNode node = webNode(server.url(), "secure-web");
    ASSERT_EQ(node.url.rfind("https://", 0), 0u);
    node.tls = PacsTls{certs.caFile, {}, {}};
    dicomweb::echo(node, kTimeouts);
    const fs::path out = dir.path / "out";
    EXPECT_EQ(dicomweb::retrieve(node, kTimeouts, "1.2", "1.2.3", out).received, 1);
    ASSERT_EQ(filesIn(out).size(), 1u) << "the instance came over https, whole";

    node.tls = PacsTls{certs.otherCaFile, {}, {}};
    try {
        dicomweb::echo(node, kTimeouts);
        FAIL() << "a certificate from another CA was accepted";
    } catch (const hdrvr::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("node 'secure-web'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("certificate does not verify"), std::string::npos) << msg;
        EXPECT_NE(msg.find(certs.otherCaFile.string()), std::string::npos) << msg;
    }
    node.tls.reset();  // the system's store knows no test CA
    EXPECT_THROW(dicomweb::echo(node, kTimeouts), hdrvr::InputError);
    // The right CA, but a certificate for another host name: the host name is checked too.
    auto misnamed = fakeArchive("", certs.misnamedCertificate.string(), certs.misnamedKey.string());
    PacsNode other = webNode(misnamed.url(), "misnamed");
    other.tls = PacsTls{certs.caFile, {}, {}};
    const std::string msg = messageOf([&] { dicomweb::echo(other, kTimeouts); });
    EXPECT_NE(msg.find("certificate does not verify"), std::string::npos) << msg;
    EXPECT_NE(msg.find("127.0.0.1"), std::string::npos) << "curl names the host the certificate does not match: " << msg;
}

TEST(DicomwebFailures, A500IsANetworkErrorWithTheStatus) {
    TempDir dir{"dicomweb-500"};
    auto server = fakeArchive("HTTP/1.1 500 Internal Server Error\r\nContent-Length: 12\r\n\r\ndisk on fire");
    const PacsNode node = webNode(server.url(), "failing");
    try {
        dicomweb::retrieve(node, kTimeouts, "1.2", "1.2.3", dir.path / "out");
        FAIL() << "a 500 was taken for an answer";
    } catch (const hdrvr::NetworkError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("node 'failing'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("HTTP 500"), std::string::npos) << msg;
        EXPECT_NE(msg.find("disk on fire"), std::string::npos) << msg;
    }
    EXPECT_TRUE(filesIn(dir.path / "out").empty());
}

TEST(DicomwebFailures, ATruncatedMultipartAnswerLeavesNoPartialInstance) {
    TempDir dir{"dicomweb-truncated"};
    std::ifstream in(filesIn(kGe).at(0), std::ios::binary);
    const std::string instance((std::istreambuf_iterator<char>(in)), {});
    const std::string head = "HTTP/1.1 200 OK\r\nContent-Type: multipart/related; type=\"application/dicom\"; boundary=XyZ\r\n\r\n";
    const std::string part = "--XyZ\r\nContent-Type: application/dicom\r\n\r\n";
    // Without a length the end of the connection ends the body (HTTP/1.1 §6.3): only the missing
    // closing boundary tells that it was cut. With a length, libcurl sees the short body itself.
    for (const bool withLength : {false, true}) {
        const std::string body = part + instance.substr(0, instance.size() / 2);
        const std::string answer = withLength ? "HTTP/1.1 200 OK\r\nContent-Type: multipart/related; type=\"application/dicom\"; "
                                                "boundary=XyZ\r\nContent-Length: " +
                                                    std::to_string(body.size() * 2) + "\r\n\r\n" + body
                                              : head + body;
        auto server = fakeArchive(answer);
        const fs::path out = dir.path / (withLength ? "with-length" : "without-length");
        try {
            dicomweb::retrieve(webNode(server.url(), "cut"), kTimeouts, "1.2", "1.2.3", out);
            FAIL() << "a truncated answer was taken whole";
        } catch (const hdrvr::NetworkError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find("node 'cut'"), std::string::npos) << msg;
            EXPECT_NE(msg.find(withLength ? "lost mid-answer" : "truncated"), std::string::npos) << msg;
        }
        EXPECT_TRUE(filesIn(out).empty()) << "no partial instance, no temporary file";
    }
    // The same answer whole is taken (the parser is not simply refusing everything): into an empty
    // folder, the one instance the series search counted.
    auto whole = fakeArchive(head + part + instance + "\r\n--XyZ--\r\n");
    const fs::path out = dir.path / "whole";
    const RetrieveResult r = dicomweb::retrieve(webNode(whole.url(), "whole"), kTimeouts, "1.2", "1.2.3", out);
    EXPECT_EQ(r.expected, 1);
    EXPECT_EQ(r.received, 1);
    ASSERT_EQ(filesIn(out).size(), 1u);
    EXPECT_EQ(filesIn(out)[0].filename().string(), tagOf(filesIn(kGe).at(0), DCM_SOPInstanceUID) + ".dcm");
    // Into a folder that holds an instance the series is listed first: the instance listed
    // (1.2.3.4) is asked for, another comes, and the retrieve says one did not come.
    const std::string msg = messageOf([&] { dicomweb::retrieve(webNode(whole.url(), "whole"), kTimeouts, "1.2", "1.2.3", out); });
    EXPECT_NE(msg.find("1 of 1 instances the archive holds did not come"), std::string::npos) << msg;
}

// An archive may send an instance as it holds it (transfer-syntax=*), also in a syntax the importer
// cannot decode: refused at once, naming the node, the instance and the syntax, and not kept.
TEST(DicomwebFailures, AnInstanceInASyntaxHdrvrCannotDecodeIsRefusedAndNotKept) {
    TempDir dir{"dicomweb-undecodable"};
    const fs::path source = filesIn(kGe).at(0), relabelled = dir.path / "mpeg2.dcm";
    {
        // The same instance with its file meta saying MPEG-2 (PS3.5 A.4.5): what an archive holding
        // a video would send. The data set stays as it was: the refusal must come from the meta.
        DcmFileFormat ff;
        ASSERT_TRUE(ff.loadFile(source.c_str()).good());
        ASSERT_TRUE(ff.getMetaInfo()->putAndInsertString(DCM_TransferSyntaxUID, UID_MPEG2MainProfileAtMainLevelTransferSyntax).good());
        ASSERT_TRUE(ff.saveFile(relabelled.c_str(), EXS_LittleEndianExplicit, EET_ExplicitLength, EGL_recalcGL, EPD_noChange, 0, 0,
                                EWM_dontUpdateMeta)
                        .good());
        // (DCMTK itself no longer reads the data set: explicit-length pixel data in an encapsulated syntax.)
    }
    std::ifstream in(relabelled, std::ios::binary);
    const std::string instance((std::istreambuf_iterator<char>(in)), {});
    auto server = fakeArchive("HTTP/1.1 200 OK\r\nContent-Type: multipart/related; type=\"application/dicom\"; boundary=B\r\n\r\n"
                              "--B\r\nContent-Type: application/dicom\r\n\r\n" + instance + "\r\n--B--\r\n");
    const fs::path out = dir.path / "out";
    try {
        dicomweb::retrieve(webNode(server.url(), "video-archive"), kTimeouts, "1.2", "1.2.3", out);
        FAIL() << "an undecodable instance was kept";
    } catch (const hdrvr::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("node 'video-archive'"), std::string::npos) << msg;
        EXPECT_NE(msg.find(tagOf(source, DCM_SOPInstanceUID)), std::string::npos) << msg;
        EXPECT_NE(msg.find(UID_MPEG2MainProfileAtMainLevelTransferSyntax), std::string::npos) << msg;
        EXPECT_NE(msg.find("cannot decode"), std::string::npos) << msg;
    }
    EXPECT_TRUE(filesIn(out).empty()) << "nothing kept, no temporary file";
}

TEST(DicomwebFailures, AServerThatNeverAnswersTimesOutWithinTheConfiguredTime) {
    TempDir dir{"dicomweb-silent"};
    hdrvr::test::LoopbackHttpServer server([](const std::string&) { return hdrvr::test::LoopbackHttpServer::Answer{{}, true}; });
    const PacsTimeouts quick{1, 1, 1};
    const auto start = std::chrono::steady_clock::now();
    const std::string msg = messageOf([&] { dicomweb::echo(webNode(server.url(), "silent"), quick); });
    const auto took = std::chrono::steady_clock::now() - start;
    EXPECT_NE(msg.find("node 'silent'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no answer in time"), std::string::npos) << msg;
    EXPECT_THROW(dicomweb::echo(webNode(server.url(), "silent"), quick), hdrvr::NetworkError);
    // 1 s asked for; the default (60 s) would far exceed this bound.
    EXPECT_LT(took, std::chrono::seconds(10));
    const hdrvr::test::ClosedLoopbackPort closed;
    EXPECT_THROW(dicomweb::echo(webNode("http://127.0.0.1:" + std::to_string(closed.port()), "closed"), quick), hdrvr::NetworkError);
}

}  // namespace
