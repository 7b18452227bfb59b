#pragma once
// A real archive for the PACS tests: Debian's Orthanc started by the test as dicom/net's private
// archive, with a configuration of its own in a temporary folder (storage and index there too), its
// DIMSE and HTTP ports chosen free on 127.0.0.1, HTTP remote access off, and hdrvr known as a modality (C-MOVE needs that to reach
// hdrvr's C-STORE SCP; Orthanc 1.10 answers C-FIND/C-GET/C-MOVE only for allowed callers). Killed
// at destruction, also when a test fails. Loopback only: nothing here contacts another address.
#include "dicom/net/private_archive.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#ifndef HDRVR_ORTHANC
#define HDRVR_ORTHANC ""
#endif
#ifndef HDRVR_ORTHANC_DICOMWEB
#define HDRVR_ORTHANC_DICOMWEB ""
#endif

namespace hdrvr::test {

// A TCP port on 127.0.0.1 that was free a moment ago (dicom/net/private_archive.h).
using dicom::net::freeLoopbackPort;

// A loopback port held bound but not listening while the object lives: a connection to it is
// refused at once, and no other process (another test's Orthanc) can take the port meanwhile.
class ClosedLoopbackPort {
public:
    ClosedLoopbackPort() : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
            ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0)
            throw std::runtime_error("cannot bind a loopback socket to hold a closed port");
        port_ = ntohs(a.sin_port);
    }
    ~ClosedLoopbackPort() { ::close(fd_); }
    ClosedLoopbackPort(const ClosedLoopbackPort&) = delete;
    ClosedLoopbackPort& operator=(const ClosedLoopbackPort&) = delete;
    int port() const { return port_; }

private:
    int fd_, port_ = 0;
};

// A plain HTTP/1.0 GET to 127.0.0.1:port; returns the status code (0: no answer) and the body.
inline std::pair<int, std::string> loopbackHttpGet(int port, const std::string& path) {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0) return {0, {}};
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<uint16_t>(port));
    if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(s);
        return {0, {}};
    }
    const std::string req = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(s, req.data(), req.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(req.size())) {
        ::close(s);
        return {0, {}};
    }
    std::string resp;
    char buf[4096];
    ssize_t n;
    while ((n = ::recv(s, buf, sizeof buf, 0)) > 0) resp.append(buf, static_cast<size_t>(n));
    ::close(s);
    if (resp.rfind("HTTP/", 0) != 0 || resp.size() < 12) return {0, {}};
    const size_t body = resp.find("\r\n\r\n");
    return {std::stoi(resp.substr(9, 3)), body == std::string::npos ? std::string() : resp.substr(body + 4)};
}

// What an Orthanc is started with beyond the plain DIMSE and HTTP archive.
struct OrthancOptions {
    bool dicomweb = false;          // Debian's orthanc-dicomweb plugin at /dicom-web/
    std::string user, password;     // HTTP basic authentication with this one registered user
    std::string httpsBundle;        // HTTPS with this PEM (certificate, then its key)
    // DIMSE over TLS: Orthanc's certificate and key, and the CA its callers' certificates must verify against.
    std::string dicomTlsCertificate, dicomTlsKey, dicomTlsTrusted;
};

// The private archive of dicom/net/private_archive.h (one place starts Orthanc), with the
// executable and the DICOMweb plugin CMake found.
class OrthancServer {
public:
    static constexpr const char* kAeTitle = "ORTHANC";

    // `hdrvrAet`@127.0.0.1:`hdrvrScpPort` is the modality C-MOVE sends to.
    OrthancServer(std::filesystem::path dir, const std::string& hdrvrAet, int hdrvrScpPort, const OrthancOptions& options = {})
        : archive_(std::move(dir), archiveOptions(hdrvrAet, hdrvrScpPort, options)) {}

    // Starts Orthanc on the same storage (again, after kill()) and waits until its HTTP API answers.
    void start() { archive_.start(); }
    // SIGKILL, as a crash or a pulled cable would end it: no goodbye on open associations.
    void kill() { archive_.kill(); }

    int dicomPort() const { return archive_.dicomPort(); }
    int httpPort() const { return archive_.httpPort(); }
    std::string node() const { return std::string(kAeTitle) + "@127.0.0.1:" + std::to_string(dicomPort()); }
    std::pair<int, std::string> get(const std::string& path) const { return loopbackHttpGet(httpPort(), path); }
    // The DICOMweb base URL (with the plugin enabled).
    std::string dicomwebUrl() const { return archive_.dicomWebUrl(); }

private:
    static dicom::net::PrivateArchiveOptions archiveOptions(const std::string& hdrvrAet, int hdrvrScpPort, const OrthancOptions& o) {
        namespace fs = std::filesystem;
        if (std::string(HDRVR_ORTHANC).empty() || !fs::exists(HDRVR_ORTHANC))
            throw std::runtime_error("Orthanc is not installed (Debian package 'orthanc', packaging/debian-build-deps.txt)");
        if (o.dicomweb && (std::string(HDRVR_ORTHANC_DICOMWEB).empty() || !fs::exists(HDRVR_ORTHANC_DICOMWEB)))
            throw std::runtime_error("Orthanc's DICOMweb plugin is not installed (Debian package 'orthanc-dicomweb')");
        dicom::net::PrivateArchiveOptions a;
        a.orthanc = HDRVR_ORTHANC;
        a.aeTitle = kAeTitle;
        a.moveDestinations = {{"hdrvr", hdrvrAet, hdrvrScpPort}};
        a.dicomWeb = o.dicomweb;
        a.dicomWebPlugin = HDRVR_ORTHANC_DICOMWEB;
        a.user = o.user;
        a.password = o.password;
        a.httpsBundle = o.httpsBundle;
        if (!o.dicomTlsCertificate.empty()) a.dicomTls = dicom::net::PrivateArchiveTls{o.dicomTlsCertificate, o.dicomTlsKey, o.dicomTlsTrusted};
        return a;
    }

    dicom::net::PrivateArchive archive_;
};

}  // namespace hdrvr::test
