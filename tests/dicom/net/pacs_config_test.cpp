// The site configuration: the user's file shadows the site's, credentials files must be the user's
// own and closed to others, bad fields are named, and NODE resolves by name or inline.
#include "dicom/net/pacs_config.h"

#include "core/error.h"
#include "support/dicom_files.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sys/stat.h>

namespace {

namespace fs = std::filesystem;
using namespace hdrvr::dicom::net;
using hdrvr::test::TempDir;

void write(const fs::path& file, const std::string& text) {
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
}

std::string errorOf(const std::vector<fs::path>& files) {
    try {
        loadPacsConfig(files);
    } catch (const hdrvr::InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(PacsConfig, TheUsersFileShadowsTheSitesSettingsAndNodes) {
    const TempDir dir("pacs-config");
    const fs::path site = dir.path / "etc" / "pacs.json", user = dir.path / "home" / "pacs.json";
    write(site, R"({"ae_title": "SITE", "scp_port": 11113, "timeouts_s": {"connect": 3},
                   "nodes": [{"name": "archive", "ae_title": "MAIN", "host": "pacs.example.org", "port": 104},
                             {"name": "web", "url": "https://pacs.example.org/dicom-web"}]})");
    write(user, R"({"ae_title": "MINE", "nodes": [{"name": "archive", "ae_title": "TEST", "host": "127.0.0.1", "port": 4242}]})");
    const PacsConfig c = loadPacsConfig({site, dir.path / "missing.json", user});
    EXPECT_EQ(c.aeTitle, "MINE");
    EXPECT_EQ(c.scpPort, 11113);
    EXPECT_EQ(c.timeouts.connect_s, 3);
    EXPECT_EQ(c.timeouts.dimse_s, PacsTimeouts{}.dimse_s);
    ASSERT_EQ(c.nodes.size(), 2u);
    EXPECT_EQ(c.nodes[0].name, "archive");
    EXPECT_EQ(c.nodes[0].aeTitle, "TEST");
    EXPECT_EQ(c.nodes[0].source, user);
    EXPECT_FALSE(c.nodes[1].isDimse());
    EXPECT_EQ(c.files.size(), 2u);  // the missing file is no error
    EXPECT_EQ(resolveNode(c, "archive").port, 4242);
}

TEST(PacsConfig, ACredentialsFileOthersCanReadIsRefusedNamingItsMode) {
    const TempDir dir("pacs-credentials");
    const fs::path config = dir.path / "pacs.json", secret = dir.path / "web.credentials";
    write(config, R"({"nodes": [{"name": "web", "url": "https://pacs.example.org/dicom-web", "credentials": "web.credentials"}]})");
    write(secret, "user:password\n");
    ::chmod(secret.c_str(), 0644);
    const std::string e = errorOf({config});
    EXPECT_NE(e.find(secret.string()), std::string::npos) << e;
    EXPECT_NE(e.find("0644"), std::string::npos) << e;
    ::chmod(secret.c_str(), 0640);
    EXPECT_NE(errorOf({config}).find("0640"), std::string::npos);
    ::chmod(secret.c_str(), 0600);
    const PacsConfig c = loadPacsConfig({config});
    ASSERT_EQ(c.nodes.size(), 1u);
    EXPECT_EQ(c.nodes[0].credentials, secret);  // resolved against the configuration's folder
    fs::remove(secret);
    EXPECT_NE(errorOf({config}).find("cannot be read"), std::string::npos);
}

TEST(PacsConfig, TlsFilesAreResolvedAgainstTheConfigurationAndTheKeyMustBePrivate) {
    const TempDir dir("pacs-tls");
    const fs::path config = dir.path / "pacs.json";
    write(config, R"({"nodes": [{"name": "secure", "ae_title": "ORTHANC", "host": "127.0.0.1", "port": 2762,
                     "tls": {"ca_file": "ca.pem", "certificate": "me.pem", "private_key": "me.key"}},
                    {"name": "web", "url": "https://pacs.example.org/dicom-web", "tls": {"ca_file": "ca.pem"}}]})");
    for (const char* f : {"ca.pem", "me.pem", "me.key"}) write(dir.path / f, "PEM\n");
    ::chmod((dir.path / "me.key").c_str(), 0644);
    const std::string e = errorOf({config});
    EXPECT_NE(e.find("private key file"), std::string::npos) << e;
    EXPECT_NE(e.find("0644"), std::string::npos) << e;
    ::chmod((dir.path / "me.key").c_str(), 0600);
    const PacsConfig c = loadPacsConfig({config});
    ASSERT_EQ(c.nodes.size(), 2u);
    ASSERT_TRUE(c.nodes[0].tls.has_value());
    EXPECT_EQ(c.nodes[0].tls->caFile, dir.path / "ca.pem");
    EXPECT_EQ(c.nodes[0].tls->privateKey, dir.path / "me.key");
    ASSERT_TRUE(c.nodes[1].tls.has_value());
    EXPECT_TRUE(c.nodes[1].tls->certificate.empty());
    EXPECT_THROW(resolveNode(c, "https://user:secret@pacs/dicom-web"), hdrvr::InputError) << "no password in a URL";
}

TEST(PacsConfig, BadFieldsAreNamedWithTheFile) {
    const TempDir dir("pacs-bad");
    const fs::path f = dir.path / "pacs.json";
    const std::pair<const char*, const char*> rows[] = {
        {R"({"nodes": [{"name": "a", "ae_title": "X", "host": "h", "port": 0}]})", "not a TCP port"},
        {R"({"nodes": [{"name": "a", "ae_title": "X", "host": "h", "port": 70000}]})", "not a TCP port"},
        {R"({"nodes": [{"name": "a", "ae_title": "SEVENTEEN_CHARS_X", "host": "h", "port": 1}]})", "not an AE title"},
        {R"({"nodes": [{"name": "a", "ae_title": "X", "host": "h"}]})", "missing 'port'"},
        {R"({"nodes": [{"name": "a", "ae_title": "X", "host": "h", "port": 1, "url": "http://x"}]})", "both"},
        {R"({"nodes": [{"name": "a", "url": "ftp://x"}]})", "not an http"},
        {R"({"nodes": [{"name": "a", "url": "http://x"}, {"name": "a", "url": "http://y"}]})", "defined twice"},
        {R"({"nodes": [{"name": "a", "url": "http://x", "password": "secret"}]})", "unknown field 'password'"},
        {R"({"nodes": [{"name": "a", "url": "https://user:pw@x/dicom-web"}]})", "credentials file"},
        {R"({"nodes": [{"name": "a", "url": "http://x", "tls": {"ca_file": "pacs.json"}}]})", "is http://, not https://"},
        {R"({"nodes": [{"name": "a", "url": "https://x", "tls": {"ca_file": "missing.pem"}}]})", "is not a file"},
        {R"({"nodes": [{"name": "a", "url": "https://x", "tls": {"verify": false}}]})", "unknown field 'verify'"},
        {R"({"nodes": [{"name": "a", "ae_title": "X", "host": "h", "port": 1, "tls": {}}]})", "needs 'ca_file'"},
        {R"({"nodes": [{"name": "a", "ae_title": "X", "host": "h", "port": 1, "tls": {"ca_file": "pacs.json", "certificate": "pacs.json"}}]})",
         "go together"},
        {R"({"timeouts_s": {"connect": -1}})", "not a timeout"},
        {R"({"ae_title": ""})", "not an AE title"},
        {R"({"nodes": )", "not JSON"},
    };
    for (const auto& [text, expected] : rows) {
        write(f, text);
        const std::string e = errorOf({f});
        EXPECT_NE(e.find(expected), std::string::npos) << text << " → " << e;
        EXPECT_NE(e.find(f.string()), std::string::npos) << text << " → " << e;
    }
}

TEST(PacsConfig, ANodeIsAConfiguredNameOrInline) {
    PacsConfig c;
    c.nodes.push_back({"archive", "MAIN", "pacs", 104, "", {}, {}, {}});
    EXPECT_EQ(resolveNode(c, "archive").aeTitle, "MAIN");
    const PacsNode inl = resolveNode(c, "ORTHANC@127.0.0.1:4242");
    EXPECT_EQ(inl.aeTitle, "ORTHANC");
    EXPECT_EQ(inl.host, "127.0.0.1");
    EXPECT_EQ(inl.port, 4242);
    EXPECT_EQ(resolveNode(c, "https://pacs/dicom-web").url, "https://pacs/dicom-web");
    for (const char* bad : {"archiv", "A@h:0", "A@h:99999", "A@h:12x", "@h:104"}) {
        try {
            resolveNode(c, bad);
            ADD_FAILURE() << bad << " resolved";
        } catch (const hdrvr::InputError& e) {
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
    try {
        resolveNode(c, "archiv");
    } catch (const hdrvr::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("archive"), std::string::npos) << "lists the configured names: " << e.what();
    }
}

}  // namespace

namespace {

TEST(PacsConfig, TheStudyCacheFolderAndLimitAreReadAndCheckedAndARelativeFolderIsTheFilesSibling) {
    const TempDir dir("pacs-cache");
    const fs::path file = dir.path / "pacs.json";
    EXPECT_TRUE(loadPacsConfig({}).cache.folder.empty()) << "empty: the default folder";
    write(file, R"({"cache": {"folder": "studies", "max_gib": 2.5}})");
    const PacsConfig c = loadPacsConfig({file});
    EXPECT_EQ(c.cache.folder, dir.path / "studies");
    EXPECT_EQ(c.cache.maxGib, 2.5);
    write(file, R"({"cache": {"max_gib": 0}})");
    EXPECT_NE(errorOf({file}).find("cache.max_gib 0"), std::string::npos) << errorOf({file});
    write(file, R"({"cache": {"size": 3}})");
    EXPECT_NE(errorOf({file}).find("unknown field 'size'"), std::string::npos) << errorOf({file});
}

}  // namespace

namespace {
PacsNode webNodeWith(const std::string& url, const std::string& credentials) {
    PacsNode n;
    n.name = "web";
    n.url = url;
    n.credentials = credentials;
    return n;
}
}  // namespace

TEST(PacsConfig, CredentialsOverPlainHttpBeyondTheLoopbackAreWarnedOf) {
    struct Row {
        std::string url, credentials;
        bool warned;
    };
    const std::vector<Row> rows = {
        {"http://pacs.example.org/dicom-web", "/home/me/web.credentials", true},
        {"http://PACS.example.org:8042/dicom-web", "/home/me/web.credentials", true},
        {"http://10.0.0.7/dicom-web", "/home/me/web.credentials", true},
        {"http://127.0.0.1.example.org/dicom-web", "/home/me/web.credentials", true},  // a name, not the loopback
        {"http://localhost.example.org/dicom-web", "/home/me/web.credentials", true},
        {"http://127.0.0.256/dicom-web", "/home/me/web.credentials", true},            // not an IPv4 address
        {"http://[2001:db8::1]:8042/dicom-web", "/home/me/web.credentials", true},
        {"https://pacs.example.org/dicom-web", "/home/me/web.credentials", false},      // encrypted
        {"http://pacs.example.org/dicom-web", "", false},                               // nothing secret sent
        {"http://127.0.0.1:8042/dicom-web", "/home/me/web.credentials", false},         // loopback
        {"http://127.3.2.1/dicom-web", "/home/me/web.credentials", false},
        {"http://LocalHost:8042/dicom-web", "/home/me/web.credentials", false},
        {"http://[::1]:8042/dicom-web", "/home/me/web.credentials", false},
    };
    for (const Row& r : rows) {
        const std::string w = plainHttpCredentialsWarning(webNodeWith(r.url, r.credentials));
        EXPECT_EQ(!w.empty(), r.warned) << r.url << ": '" << w << "'";
        if (!w.empty()) {
            EXPECT_NE(w.find("node 'web'"), std::string::npos) << w;
            EXPECT_NE(w.find("plain http"), std::string::npos) << w;
            EXPECT_NE(w.find(r.credentials), std::string::npos) << "names the file, never what is in it: " << w;
        }
    }
    PacsNode dimse;
    dimse.name = "archive";
    dimse.aeTitle = "MAIN";
    dimse.host = "pacs.example.org";
    dimse.port = 104;
    EXPECT_TRUE(plainHttpCredentialsWarning(dimse).empty()) << "DIMSE carries no credentials";
}
