#pragma once
// Throwaway certificates for the TLS tests, made with the openssl command line (a build
// dependency) in the test's folder: a CA, a server certificate it signs for 127.0.0.1 and
// localhost, one it signs for another host name only (archive.invalid), a client certificate it
// signs, and a second, unrelated CA that verifies none of them.
// RSA 2048, valid for two days; nothing here is a secret worth keeping.
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace hdrvr::test {

struct TestCertificates {
    std::filesystem::path caFile, otherCaFile;
    std::filesystem::path serverCertificate, serverKey, serverBundle;  // bundle: certificate then key (Orthanc's SslCertificate)
    std::filesystem::path clientCertificate, clientKey;
    std::filesystem::path misnamedCertificate, misnamedKey;  // for archive.invalid, not 127.0.0.1

    explicit TestCertificates(const std::filesystem::path& dir) {
        namespace fs = std::filesystem;
        fs::create_directories(dir);
        const auto p = [&](const char* n) { return dir / n; };
        const auto run = [&](const std::string& cmd) {
            const std::string full = cmd + " >>" + (dir / "openssl.log").string() + " 2>&1";
            if (std::system(full.c_str()) != 0) throw std::runtime_error("openssl failed: " + cmd + " (see " + (dir / "openssl.log").string() + ")");
        };
        const auto ca = [&](const char* name, const char* cn) {
            run("openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj '/CN=" + std::string(cn) + "' -keyout " +
                p((std::string(name) + ".key").c_str()).string() + " -out " + p((std::string(name) + ".pem").c_str()).string());
        };
        const auto leaf = [&](const char* name, const char* cn, const char* ext) {
            std::ofstream(p((std::string(name) + ".ext").c_str())) << ext;
            const std::string key = p((std::string(name) + ".key").c_str()).string(), csr = p((std::string(name) + ".csr").c_str()).string();
            run("openssl req -newkey rsa:2048 -nodes -subj '/CN=" + std::string(cn) + "' -keyout " + key + " -out " + csr);
            run("openssl x509 -req -days 2 -in " + csr + " -CA " + p("ca.pem").string() + " -CAkey " + p("ca.key").string() +
                " -CAcreateserial -extfile " + p((std::string(name) + ".ext").c_str()).string() + " -out " +
                p((std::string(name) + ".pem").c_str()).string());
            ::chmod(key.c_str(), 0600);
        };
        ca("ca", "hdrvr test CA");
        ca("other-ca", "unrelated test CA");
        leaf("server", "127.0.0.1", "basicConstraints=CA:FALSE\nsubjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth,clientAuth\n");
        leaf("misnamed", "archive.invalid", "basicConstraints=CA:FALSE\nsubjectAltName=DNS:archive.invalid\nextendedKeyUsage=serverAuth\n");
        leaf("client", "hdrvr", "basicConstraints=CA:FALSE\nextendedKeyUsage=clientAuth,serverAuth\n");
        caFile = p("ca.pem");
        otherCaFile = p("other-ca.pem");
        serverCertificate = p("server.pem");
        serverKey = p("server.key");
        clientCertificate = p("client.pem");
        clientKey = p("client.key");
        misnamedCertificate = p("misnamed.pem");
        misnamedKey = p("misnamed.key");
        serverBundle = p("server-bundle.pem");
        std::ifstream c(serverCertificate), k(serverKey);
        std::ofstream(serverBundle) << std::string(std::istreambuf_iterator<char>(c), {}) << std::string(std::istreambuf_iterator<char>(k), {});
    }
};

}  // namespace hdrvr::test
