#pragma once
// A real archive for the PACS tests: Debian's Orthanc started by the test with a configuration of
// its own in a temporary folder (storage and index there too), its DIMSE and HTTP ports chosen free
// on 127.0.0.1, HTTP remote access off, and hdrvr known as a modality (C-MOVE needs that to reach
// hdrvr's C-STORE SCP; Orthanc 1.10 answers C-FIND/C-GET/C-MOVE only for allowed callers). Killed
// at destruction, also when a test fails. Loopback only: nothing here contacts another address.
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

// A TCP port on 127.0.0.1 that was free a moment ago: the kernel's pick for a socket bound to port 0
// (asked again while it is one of `avoid`, the ports this test has already handed out).
inline int freeLoopbackPort(std::initializer_list<int> avoid = {}) {
    for (;;) {
        const int s = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        a.sin_port = 0;
        socklen_t len = sizeof a;
        if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
            ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
            if (s >= 0) ::close(s);
            throw std::runtime_error("cannot bind a loopback socket to find a free port");
        }
        ::close(s);
        const int port = ntohs(a.sin_port);
        if (std::find(avoid.begin(), avoid.end(), port) == avoid.end()) return port;
    }
}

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

class OrthancServer {
public:
    static constexpr const char* kAeTitle = "ORTHANC";

    // `hdrvrAet`@127.0.0.1:`hdrvrScpPort` is the modality C-MOVE sends to.
    OrthancServer(std::filesystem::path dir, const std::string& hdrvrAet, int hdrvrScpPort, const OrthancOptions& options = {})
        : dir_(std::move(dir)),
          https_(!options.httpsBundle.empty()),
          dicomPort_(freeLoopbackPort({hdrvrScpPort})),
          httpPort_(freeLoopbackPort({hdrvrScpPort, dicomPort_})) {
        namespace fs = std::filesystem;
        fs::create_directories(dir_ / "storage");
        fs::create_directories(dir_ / "index");
        if (options.dicomweb && (std::string(HDRVR_ORTHANC_DICOMWEB).empty() || !fs::exists(HDRVR_ORTHANC_DICOMWEB)))
            throw std::runtime_error("Orthanc's DICOMweb plugin is not installed (Debian package 'orthanc-dicomweb')");
        const auto quoted = [](const std::string& v) { return "\"" + v + "\""; };
        std::string extra;
        if (options.dicomweb)
            extra += "  \"DicomWeb\": {\"Enable\": true, \"Root\": \"/dicom-web/\", \"EnableWado\": false},\n";
        if (!options.user.empty())
            extra += "  \"RegisteredUsers\": {" + quoted(options.user) + ": " + quoted(options.password) + "},\n";
        if (https_) extra += "  \"SslCertificate\": " + quoted(options.httpsBundle) + ",\n";
        if (!options.dicomTlsCertificate.empty())
            extra += "  \"DicomTlsEnabled\": true,\n  \"DicomTlsCertificate\": " + quoted(options.dicomTlsCertificate) +
                     ",\n  \"DicomTlsPrivateKey\": " + quoted(options.dicomTlsKey) + ",\n  \"DicomTlsTrustedCertificates\": " +
                     quoted(options.dicomTlsTrusted) + ",\n  \"DicomTlsRemoteCertificateRequired\": true,\n";
        std::ofstream(dir_ / "orthanc.json") << "{\n" << extra << R"(
  "Name": "hdrvr-test",
  "StorageDirectory": ")" << (dir_ / "storage").string() << R"(",
  "IndexDirectory": ")" << (dir_ / "index").string() << R"(",
  "DicomServerEnabled": true,
  "DicomAet": ")" << kAeTitle << R"(",
  "DicomPort": )" << dicomPort_ << R"(,
  "DicomCheckCalledAet": true,
  "DicomAlwaysAllowEcho": true,
  "DicomAlwaysAllowStore": true,
  "DicomAlwaysAllowFind": true,
  "DicomAlwaysAllowGet": true,
  "DicomAlwaysAllowMove": true,
  "DicomModalities": {"hdrvr": [")" << hdrvrAet << R"(", "127.0.0.1", )" << hdrvrScpPort << R"(]},
  "DicomAssociationCloseDelay": 0,
  "HttpServerEnabled": true,
  "HttpPort": )" << httpPort_ << R"(,
  "RemoteAccessAllowed": false,
  "AuthenticationEnabled": )" << (options.user.empty() ? "false" : "true") << R"(,
  "SslEnabled": )" << (https_ ? "true" : "false") << R"(,
  "Plugins": [)" << (options.dicomweb ? quoted(HDRVR_ORTHANC_DICOMWEB) : "") << R"(],
  "SaveJobs": false,
  "StorageCompression": false,
  "OverwriteInstances": false
})";
        start();
    }
    ~OrthancServer() { kill(); }
    OrthancServer(const OrthancServer&) = delete;
    OrthancServer& operator=(const OrthancServer&) = delete;

    // Starts Orthanc on the same storage (again, after kill()) and waits until its HTTP API answers.
    void start() {
        namespace fs = std::filesystem;
        if (std::string(HDRVR_ORTHANC).empty() || !fs::exists(HDRVR_ORTHANC))
            throw std::runtime_error("Orthanc is not installed (Debian package 'orthanc', packaging/debian-build-deps.txt)");
        const std::string log = (dir_ / "orthanc.log").string(), config = (dir_ / "orthanc.json").string();
        pid_ = ::fork();
        if (pid_ == 0) {
            if (FILE* f = std::freopen(log.c_str(), "a", stdout)) (void)f;
            ::dup2(STDOUT_FILENO, STDERR_FILENO);
            ::execl(HDRVR_ORTHANC, "Orthanc", config.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (std::chrono::steady_clock::now() < deadline) {
            int status = 0;
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                throw std::runtime_error("Orthanc exited at start; see " + log);
            }
            // Over HTTPS (or with authentication) the plain GET gets no 200; a listening port is enough.
            const int code = loopbackHttpGet(httpPort_, "/system").first;
            if (code == 200 || code == 401 || (https_ && portListening(httpPort_))) return;
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        kill();
        throw std::runtime_error("Orthanc did not answer on 127.0.0.1:" + std::to_string(httpPort_) + " within 60 s; see " + log);
    }

    // SIGKILL, as a crash or a pulled cable would end it: no goodbye on open associations.
    void kill() {
        if (pid_ <= 0) return;
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        pid_ = -1;
    }

    int dicomPort() const { return dicomPort_; }
    int httpPort() const { return httpPort_; }
    std::string node() const { return std::string(kAeTitle) + "@127.0.0.1:" + std::to_string(dicomPort_); }
    std::pair<int, std::string> get(const std::string& path) const { return loopbackHttpGet(httpPort_, path); }
    // The DICOMweb base URL (with the plugin enabled).
    std::string dicomwebUrl() const { return std::string(https_ ? "https" : "http") + "://127.0.0.1:" + std::to_string(httpPort_) + "/dicom-web"; }

private:
    static bool portListening(int port) {
        const int s = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        a.sin_port = htons(static_cast<uint16_t>(port));
        const bool ok = s >= 0 && ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
        if (s >= 0) ::close(s);
        return ok;
    }

    std::filesystem::path dir_;
    bool https_;
    int dicomPort_, httpPort_;
    pid_t pid_ = -1;
};

}  // namespace hdrvr::test
