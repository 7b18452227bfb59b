// The study cache: folders by UID (and nothing outside the cache), sizes summed over every file of
// a study, eviction of the least recently used studies until under the limit, never a protected
// one, and the default folder from XDG_CACHE_HOME or HOME.
#include "dicom/net/study_cache.h"
#include "core/error.h"
#include "support/dicom_files.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>

namespace hdrvr::dicom::net {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

void writeBytes(const fs::path& file, size_t n) {
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << std::string(n, 'x');
}

// A study of `bytes` bytes in two series, last used at `t0 + age`.
void addStudy(const StudyCache& c, const std::string& study, size_t bytes, fs::file_time_type when) {
    writeBytes(c.seriesFolder(study, "1.2.1") / "1.2.1.1.dcm", bytes / 2);
    writeBytes(c.seriesFolder(study, "1.2.2") / "1.2.2.1.dcm", bytes - bytes / 2);
    c.touch(study, when);
}

TEST(StudyCache, FoldersAreNamedByUidAndAnythingElseIsRefused) {
    const StudyCache c("/cache", 100);
    EXPECT_EQ(c.studyFolder("1.2.3"), fs::path("/cache/1.2.3"));
    EXPECT_EQ(c.seriesFolder("1.2.3", "1.2.3.4"), fs::path("/cache/1.2.3/1.2.3.4"));
    for (const char* bad : {"", "..", "../etc", "1.2/3", "1.02", "abc"}) {
        EXPECT_THROW(c.studyFolder(bad), InputError) << bad;
        EXPECT_THROW(c.seriesFolder("1.2.3", bad), InputError) << bad;
    }
    EXPECT_THROW(StudyCache("/cache", 0), InputError);
    EXPECT_THROW(StudyCache("", 100), InputError);
}

TEST(StudyCache, SizesCountEveryFileAndStudiesComeLeastRecentlyUsedFirst) {
    test::TempDir t("hdrvr-cache-test");
    const StudyCache c(t.path / "studies", 1000);
    EXPECT_TRUE(c.studies().empty()) << "a cache folder not made yet is empty";
    const auto t0 = fs::file_time_type::clock::now() - 1h;
    addStudy(c, "1.1", 300, t0 + 2min);
    addStudy(c, "1.2", 101, t0);
    addStudy(c, "1.3", 50, t0 + 1min);
    fs::create_directories(t.path / "studies" / ".1.4.123.0.tmp");  // a study being evicted: not counted
    writeBytes(t.path / "studies" / ".1.4.123.0.tmp" / "x.dcm", 999);
    const auto s = c.studies();
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0].studyInstanceUid, "1.2");
    EXPECT_EQ(s[1].studyInstanceUid, "1.3");
    EXPECT_EQ(s[2].studyInstanceUid, "1.1");
    EXPECT_EQ(s[0].bytes, 101u) << "both series and the empty .last-used file";
    EXPECT_EQ(s[2].bytes, 300u);
    EXPECT_EQ(c.totalBytes(), 451u);
    // Using a study moves it to the end.
    c.touch("1.2");
    EXPECT_EQ(c.studies().back().studyInstanceUid, "1.2");
}

TEST(StudyCache, EvictionRemovesTheOldestUntilUnderTheLimitAndNeverAProtectedStudy) {
    test::TempDir t("hdrvr-cache-test");
    const auto t0 = fs::file_time_type::clock::now() - 1h;
    const auto fill = [&](const StudyCache& c) {
        addStudy(c, "1.1", 400, t0);          // oldest
        addStudy(c, "1.2", 300, t0 + 1min);
        addStudy(c, "1.3", 200, t0 + 2min);
        addStudy(c, "1.4", 100, t0 + 3min);   // newest; 1000 bytes in all
    };
    {
        const StudyCache c(t.path / "a", 1000);
        fill(c);
        EXPECT_TRUE(c.evict().empty()) << "at the limit: nothing to do";
        EXPECT_EQ(c.totalBytes(), 1000u);
    }
    {
        const StudyCache c(t.path / "b", 650);
        fill(c);
        // 1000 → 600 after the oldest (400) goes: one study is enough.
        EXPECT_EQ(c.evict(), std::vector<std::string>{"1.1"});
        EXPECT_FALSE(fs::exists(c.studyFolder("1.1")));
        EXPECT_EQ(c.totalBytes(), 600u);
    }
    {
        const StudyCache c(t.path / "c", 350);
        fill(c);
        // The oldest is open and the next one is being retrieved: the newer ones go instead.
        const auto removed = c.evict({"1.1", "1.2"});
        EXPECT_EQ(removed, (std::vector<std::string>{"1.3", "1.4"}));
        EXPECT_TRUE(fs::exists(c.studyFolder("1.1")));
        EXPECT_TRUE(fs::exists(c.studyFolder("1.2")));
        EXPECT_EQ(c.totalBytes(), 700u) << "over the limit, as the protected studies alone exceed it";
        for (const auto& e : fs::directory_iterator(t.path / "c"))
            EXPECT_TRUE(e.path().filename() == "1.1" || e.path().filename() == "1.2") << "nothing left behind: " << e.path();
    }
}

TEST(StudyCache, TheDefaultFolderFollowsXdgCacheHomeThenHome) {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    const char* home = std::getenv("HOME");
    const std::string savedXdg = xdg ? xdg : "", savedHome = home ? home : "";
    ::setenv("XDG_CACHE_HOME", "/xdg/cache", 1);
    ::setenv("HOME", "/home/reader", 1);
    EXPECT_EQ(defaultStudyCacheFolder(), fs::path("/xdg/cache/hdrvr/studies"));
    ::setenv("XDG_CACHE_HOME", "relative/is/ignored", 1);
    EXPECT_EQ(defaultStudyCacheFolder(), fs::path("/home/reader/.cache/hdrvr/studies"));
    ::unsetenv("XDG_CACHE_HOME");
    EXPECT_EQ(defaultStudyCacheFolder(), fs::path("/home/reader/.cache/hdrvr/studies"));
    if (xdg) ::setenv("XDG_CACHE_HOME", savedXdg.c_str(), 1);
    if (home) ::setenv("HOME", savedHome.c_str(), 1);
    else ::unsetenv("HOME");
}

}  // namespace
}  // namespace hdrvr::dicom::net
