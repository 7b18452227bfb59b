// Output sets: all or nothing, the overwrite rule, no writes through symlinks, unique temporaries.
#include "hdr/output_set.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <unistd.h>

using namespace hdrvr;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("hdrvr_output_set_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

std::set<std::string> namesIn(const fs::path& d) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(d)) out.insert(e.path().filename().string());
    return out;
}

void writeSet(const fs::path& target, const std::set<std::string>& names, const std::string& content, bool overwrite = false) {
    OutputSet set(target, "render", overwrite);
    for (const auto& n : names) writeFileAtomically(set.path(n), content);
    set.commit();
}

}  // namespace

TEST(OutputSet, NothingAppearsBeforeCommitAndTheSetAppearsWhole) {
    const fs::path base = freshDir("new"), target = base / "out";
    {
        OutputSet set(target, "render", false);
        writeFileAtomically(set.path("a.png"), "A");
        writeFileAtomically(set.path("report.json"), "{}");
        EXPECT_FALSE(fs::exists(target));
        set.commit();
    }
    EXPECT_EQ(namesIn(target), (std::set<std::string>{"a.png", "report.json", OutputSet::kMarker}));
    EXPECT_EQ(namesIn(base), (std::set<std::string>{"out"})) << "staging folder left behind";
    fs::remove_all(base);
}

TEST(OutputSet, AnEarlierResultIsReplacedWholeAndAnUncommittedSetLeavesNothing) {
    const fs::path base = freshDir("replace"), target = base / "out";
    writeSet(target, {"backlight.png", "panel.png", "report.json"}, "first");
    writeSet(target, {"display.png", "report.json"}, "second");
    EXPECT_EQ(namesIn(target), (std::set<std::string>{"display.png", "report.json", OutputSet::kMarker}))
        << "files of the earlier set must not stay beside the new one";
    EXPECT_EQ(slurp(target / "report.json"), "second");
    {
        OutputSet set(target, "render", false);
        writeFileAtomically(set.path("report.json"), "third, never committed");
    }  // e.g. an error or a cancel
    EXPECT_EQ(slurp(target / "report.json"), "second");
    EXPECT_EQ(namesIn(base), (std::set<std::string>{"out"}));
    fs::remove_all(base);
}

TEST(OutputSet, AFolderWithOtherFilesIsRefusedUnlessOverwrite) {
    const fs::path target = freshDir("foreign");
    writeFileAtomically(target / "notes.txt", "the user's own file");
    try {
        OutputSet set(target, "render", false);
        FAIL() << "a folder with foreign files was accepted";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("notes.txt"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
    }
    // Another command's result is foreign too.
    const fs::path other = freshDir("other");
    {
        OutputSet set(other, "present", false);
        writeFileAtomically(set.path("report.json"), "{}");
        set.commit();
    }
    EXPECT_THROW(OutputSet(other, "render", false), OutputError);
    // --overwrite: same-named files replaced, the others kept.
    writeFileAtomically(target / "report.json", "old");
    writeSet(target, {"report.json"}, "new", true);
    EXPECT_EQ(slurp(target / "notes.txt"), "the user's own file");
    EXPECT_EQ(slurp(target / "report.json"), "new");
    // A file where the folder should be.
    EXPECT_THROW(OutputSet(target / "notes.txt", "render", false), OutputError);
    fs::remove_all(target);
    fs::remove_all(other);
}

TEST(OutputSet, SymlinksInTheOutputAreReplacedNeverFollowed) {
    const fs::path base = freshDir("symlink"), victim = base / "victim.txt";
    writeFileAtomically(victim, "precious");
    const fs::path target = base / "out";
    writeSet(target, {"report.json"}, "first");
    fs::remove(target / "report.json");
    fs::create_symlink(victim, target / "report.json");
    writeSet(target, {"report.json"}, "second");
    EXPECT_EQ(slurp(victim), "precious");
    EXPECT_FALSE(fs::is_symlink(target / "report.json"));
    // A single file written atomically over a link to /dev/full replaces the link.
    fs::create_symlink("/dev/full", base / "tf.json");
    writeFileAtomically(base / "tf.json", "{}");
    EXPECT_FALSE(fs::is_symlink(base / "tf.json"));
    EXPECT_EQ(slurp(base / "tf.json"), "{}");
    fs::remove_all(base);
}

TEST(OutputSet, TemporaryNamesAreUniquePerCallAndFailuresNameTheFile) {
    const fs::path f = "/some/dir/luminance.exr";
    const fs::path a = uniqueTemporarySibling(f), b = uniqueTemporarySibling(f);
    EXPECT_NE(a, b);
    EXPECT_EQ(a.parent_path(), f.parent_path());
    EXPECT_NE(a.filename().string().find(std::to_string(::getpid())), std::string::npos);
    try {
        writeFileAtomically("/proc/hdrvr-no-such-dir/report.json", "{}");
        FAIL() << "write into /proc succeeded";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find("/proc/hdrvr-no-such-dir/report.json"), std::string::npos) << e.what();
    }
}
