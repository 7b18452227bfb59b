#pragma once
// A tiny HTTP server on 127.0.0.1 for the failures a real archive does not produce on demand: a
// thread accepting one connection at a time, reading the request head and answering what the
// test's handler returns — a whole answer, a part of one before the connection is closed, or
// nothing at all (the connection is held open, silent, until the server is destroyed). Over TLS
// too (OpenSSL) when given a certificate and key: the https tests need a server, and Debian 12's
// Orthanc 1.10.1 crashes in its web server (civetweb) on the first HTTPS request. Loopback only.
#include <openssl/err.h>
#include <openssl/ssl.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace hdrvr::test {

class LoopbackHttpServer {
public:
    struct Answer {
        std::string bytes;  // sent as they are (status line, headers, body), then the connection closes
        bool silent = false;  // send nothing and keep the connection open
    };
    // The request head (request line and headers, up to the blank line) → the answer.
    using Handler = std::function<Answer(const std::string& requestHead)>;

    // With `certificate` and `key` (PEM files): https.
    explicit LoopbackHttpServer(Handler handler, const std::string& certificate = {}, const std::string& key = {})
        : handler_(std::move(handler)) {
        if (!certificate.empty()) {
            tls_ = SSL_CTX_new(TLS_server_method());
            if (!tls_ || SSL_CTX_use_certificate_chain_file(tls_, certificate.c_str()) != 1 ||
                SSL_CTX_use_PrivateKey_file(tls_, key.c_str(), SSL_FILETYPE_PEM) != 1)
                throw std::runtime_error("cannot load the test server's certificate " + certificate);
        }
        fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 8) != 0 ||
            ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0)
            throw std::runtime_error("cannot listen on a loopback port");
        port_ = ntohs(a.sin_port);
        thread_ = std::thread([this] { serve(); });
    }
    ~LoopbackHttpServer() {
        stop_ = true;
        thread_.join();
        for (int c : held_) ::close(c);
        ::close(fd_);
        if (tls_) SSL_CTX_free(tls_);
    }
    LoopbackHttpServer(const LoopbackHttpServer&) = delete;
    LoopbackHttpServer& operator=(const LoopbackHttpServer&) = delete;

    std::string url() const { return std::string(tls_ ? "https" : "http") + "://127.0.0.1:" + std::to_string(port_); }
    std::vector<std::string> requests() const {
        const std::lock_guard lock(mutex_);
        return requests_;
    }

private:
    void serve() {
        // A client that hangs up mid-answer makes a write raise SIGPIPE in this thread (OpenSSL
        // writes without MSG_NOSIGNAL); blocked here, the write fails with EPIPE instead.
        sigset_t pipe;
        sigemptyset(&pipe);
        sigaddset(&pipe, SIGPIPE);
        pthread_sigmask(SIG_BLOCK, &pipe, nullptr);
        while (!stop_) {
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, 50) <= 0) continue;
            const int c = ::accept(fd_, nullptr, nullptr);
            if (c < 0) continue;
            SSL* ssl = nullptr;
            if (tls_) {
                timeval tv{2, 0};
                ::setsockopt(c, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
                ssl = SSL_new(tls_);
                SSL_set_fd(ssl, c);
                if (SSL_accept(ssl) != 1) {  // the client refused our certificate
                    SSL_free(ssl);
                    ::close(c);
                    continue;
                }
            }
            std::string head;
            char buf[4096];
            while (head.find("\r\n\r\n") == std::string::npos) {
                pollfd q{c, POLLIN, 0};
                if ((!ssl || SSL_pending(ssl) == 0) && ::poll(&q, 1, 2000) <= 0) break;
                const ssize_t n = ssl ? SSL_read(ssl, buf, sizeof buf) : ::recv(c, buf, sizeof buf, 0);
                if (n <= 0) break;
                head.append(buf, static_cast<size_t>(n));
            }
            head = head.substr(0, head.find("\r\n\r\n"));
            {
                const std::lock_guard lock(mutex_);
                requests_.push_back(head);
            }
            const Answer a = handler_(head);
            if (a.silent) {
                if (ssl) SSL_free(ssl);  // the socket stays open
                held_.push_back(c);
                continue;
            }
            for (size_t done = 0; done < a.bytes.size();) {
                const ssize_t n = ssl ? SSL_write(ssl, a.bytes.data() + done, static_cast<int>(a.bytes.size() - done))
                                      : ::send(c, a.bytes.data() + done, a.bytes.size() - done, MSG_NOSIGNAL);
                if (n <= 0) break;
                done += static_cast<size_t>(n);
            }
            if (ssl) {
                SSL_shutdown(ssl);
                SSL_free(ssl);
            }
            ::shutdown(c, SHUT_WR);
            ::close(c);
        }
    }

    Handler handler_;
    SSL_CTX* tls_ = nullptr;
    int fd_ = -1, port_ = 0;
    std::atomic<bool> stop_{false};
    std::vector<int> held_;
    mutable std::mutex mutex_;
    std::vector<std::string> requests_;
    std::thread thread_;
};

}  // namespace hdrvr::test
