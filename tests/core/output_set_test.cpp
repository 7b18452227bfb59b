// Output sets: all or nothing, the overwrite rule, no writes through symlinks, unique temporaries.
#include "core/output_set.h"

#include "hdr/io/image_io.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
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

TEST(OutputSet, AFolderThatIsALinkIsRefusedAndWhatItPointsToStaysAsItWas) {
    const fs::path base = freshDir("linkdir"), real = base / "real", link = base / "link";
    writeSet(real, {"report.json"}, "earlier");
    fs::create_directory_symlink(real, link);
    try {
        OutputSet set(link, "render", false);
        FAIL() << "an output folder that is a link was accepted";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(link.string()), std::string::npos) << e.what();
    }
    EXPECT_THROW(OutputSet(link, "render", true), OutputError) << "--overwrite does not make a link writable";
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_EQ(slurp(real / "report.json"), "earlier");
    EXPECT_FALSE(OutputSet::usableWithoutOverwrite(link, "render"));
    EXPECT_TRUE(OutputSet::usableWithoutOverwrite(real, "render"));
    EXPECT_FALSE(OutputSet::usableWithoutOverwrite(real, "present"));
    EXPECT_TRUE(OutputSet::usableWithoutOverwrite(base / "new", "present"));
    // A link above the target is followed: it is the path to the folder, not the output.
    writeSet(link / "inner", {"report.json"}, "through a linked parent");
    EXPECT_EQ(slurp(real / "inner" / "report.json"), "through a linked parent");
    EXPECT_EQ(namesIn(real), (std::set<std::string>{"inner", "report.json", OutputSet::kMarker}));
    fs::remove_all(base);
}

TEST(OutputSet, ACancelBeforeCommitLeavesTheEarlierSet) {
    const fs::path base = freshDir("cancel"), target = base / "out";
    writeSet(target, {"report.json"}, "earlier");
    {
        OutputSet set(target, "render", false);
        writeFileAtomically(set.path("report.json"), "cancelled while written");
        int asked = 0;
        EXPECT_THROW(set.commit([&](const ProgressReport&) { return ++asked, false; }), Cancelled);
        EXPECT_EQ(asked, 1);
    }
    EXPECT_EQ(slurp(target / "report.json"), "earlier");
    EXPECT_EQ(namesIn(base), (std::set<std::string>{"out"}));
    fs::remove_all(base);
}

TEST(OutputSet, AFileThatCannotBeWrittenIsNamedByItsPlaceInTheTarget) {
    const fs::path base = freshDir("names"), target = base / "out";
    OutputSet set(target, "render", false);
    fs::create_directory(set.path("report.json"));  // a folder where the file is to go
    try {
        writeFileAtomically(set.path("report.json"), "{}");
        FAIL() << "a file was renamed over a folder";
    } catch (const OutputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find((target / "report.json").string()), std::string::npos) << m;
        EXPECT_EQ(m.find(".staging"), std::string::npos) << "the staging folder is an implementation detail: " << m;
        EXPECT_NE(m.find(std::strerror(EISDIR)), std::string::npos) << "the system's reason: " << m;
    }
    fs::remove_all(base);
}

TEST(AtomicFile, PartsAppearWholeOnCommitAndNothingWithoutIt) {
    const fs::path base = freshDir("atomic"), file = base / "v.nrrd";
    {
        AtomicFile f(file);
        f.write("NRRD0004\n");
        EXPECT_FALSE(fs::exists(file));
    }  // not committed: an error or a cancel
    EXPECT_TRUE(namesIn(base).empty()) << "the temporary file stayed";
    writeFileAtomically(file, "earlier");
    {
        AtomicFile f(file);
        f.write("NRRD0004\n");
        f.write("rest");
        EXPECT_EQ(slurp(file), "earlier");
        f.commit();
    }
    EXPECT_EQ(slurp(file), "NRRD0004\nrest");
    EXPECT_EQ(namesIn(base), (std::set<std::string>{"v.nrrd"}));
    fs::remove_all(base);
}

TEST(OutputSet, TheImageWritersReportAFullFileWithTheSystemsReasonAndLeaveNothing) {
    // A file size limit stands in for a full disk (both fail write(2) part-way through the file): the
    // message is the system's, not the encoder's ("libpng error: Write Error").
    const fs::path base = freshDir("fsize");
    std::vector<std::uint8_t> noise(256 * 256);
    std::uint32_t x = 2463534242u;  // xorshift32: incompressible enough that the PNG exceeds the limit
    for (auto& v : noise) {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5;
        v = static_cast<std::uint8_t>(x >> 24);
    }
    Image lum(256, 256, 1);
    for (size_t i = 0; i < lum.pixels(); ++i) lum.data[i] = static_cast<float>(noise[i]) * 1.37f;
    rlimit old{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 4096;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string png, exr;
    try {
        writePng8(base / "noise.png", 256, 256, 1, noise);
    } catch (const OutputError& e) {
        png = e.what();
    }
    try {
        writeExr(base / "noise.exr", lum);
    } catch (const OutputError& e) {
        exr = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, oldHandler);
    for (const auto& [m, name] : {std::pair{png, "noise.png"}, std::pair{exr, "noise.exr"}}) {
        EXPECT_NE(m.find((base / name).string()), std::string::npos) << "[" << m << "]";
        EXPECT_NE(m.find(std::strerror(EFBIG)), std::string::npos) << "[" << m << "]";
    }
    EXPECT_TRUE(namesIn(base).empty()) << "a part of a file stayed";
    fs::remove_all(base);
}

TEST(OutputSet, AFolderLockedByAnotherWriterIsBusyNamingItAndKeepsItsSet) {
    // Another writer: its lock on the folder that holds the target (a second open file description
    // conflicts with ours even in one process) and its staging folder, which carries its process id.
    const fs::path base = freshDir("busy"), target = base / "out";
    writeSet(target, {"report.json"}, "earlier");
    fs::create_directory(base / ".out.hdrvr-4242-7.staging");
    const int other = ::open(base.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_GE(other, 0);
    ASSERT_EQ(::flock(other, LOCK_EX), 0);
    {
        OutputSet set(target, "render", false);
        writeFileAtomically(set.path("report.json"), "waiting");
        try {
            set.commit();  // waits about 10 s for the lock
            FAIL() << "committed while another writer held the lock";
        } catch (const OutputError& e) {
            EXPECT_NE(std::string(e.what()).find("busy"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("4242"), std::string::npos) << e.what();
        }
    }
    ::close(other);
    fs::remove(base / ".out.hdrvr-4242-7.staging");
    EXPECT_EQ(slurp(target / "report.json"), "earlier");
    EXPECT_EQ(namesIn(base), (std::set<std::string>{"out"}));
    fs::remove_all(base);
}

TEST(AtomicFileBatch, FilesAppearWholeWhenTheirBatchIsCommittedAndTheRestAtDestruction) {
    const fs::path d = freshDir("batch");
    const auto visible = [&] {
        std::set<std::string> names;
        for (const auto& e : fs::directory_iterator(d))
            if (e.path().filename().string().front() != '.') names.insert(e.path().filename().string());
        return names;
    };
    {
        AtomicFileBatch batch(2);
        EXPECT_TRUE(batch.add(d / "a.dcm", "first").files.empty());
        EXPECT_TRUE(visible().empty());  // written, not yet in place
        EXPECT_TRUE(batch.add(d / "b.dcm", "second").files.empty());  // full: flushing on its own thread
        EXPECT_EQ(batch.pending(), 0u);
        EXPECT_TRUE(batch.add(d / "c.dcm", "third").files.empty());
        EXPECT_EQ(batch.pending(), 1u);
        // The next full batch hands back the one flushed meanwhile.
        EXPECT_EQ(batch.add(d / "d.dcm", "fourth").files, (std::vector<fs::path>{d / "a.dcm", d / "b.dcm"}));
        EXPECT_EQ(batch.commit().files, (std::vector<fs::path>{d / "c.dcm", d / "d.dcm"}));
        EXPECT_EQ(visible(), (std::set<std::string>{"a.dcm", "b.dcm", "c.dcm", "d.dcm"}));
        EXPECT_TRUE(batch.add(d / "e.dcm", "fifth").files.empty());
        EXPECT_EQ(visible().size(), 4u);
    }  // the destructor puts the last one in place
    EXPECT_EQ(visible(), (std::set<std::string>{"a.dcm", "b.dcm", "c.dcm", "d.dcm", "e.dcm"}));
    EXPECT_EQ(slurp(d / "e.dcm"), "fifth");
    EXPECT_EQ(slurp(d / "b.dcm"), "second");
    // Nothing temporary is left behind.
    EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 5);
    fs::remove_all(d);
}

TEST(AtomicFileBatch, AFileThatCannotBePutInPlaceIsReportedAndTheOthersStillAre) {
    const fs::path d = freshDir("batch_fail");
    fs::create_directories(d / "taken.dcm" / "inside");  // a non-empty folder: rename over it fails
    AtomicFileBatch batch(10);
    batch.add(d / "ok1.dcm", "1");
    batch.add(d / "taken.dcm", "2");
    batch.add(d / "ok2.dcm", "3");
    const auto done = batch.commit();
    EXPECT_EQ(done.files, (std::vector<fs::path>{d / "ok1.dcm", d / "ok2.dcm"}));
    ASSERT_EQ(done.errors.size(), 1u);
    EXPECT_NE(done.errors.front().find("taken.dcm"), std::string::npos) << done.errors.front();
    EXPECT_TRUE(fs::is_directory(d / "taken.dcm" / "inside"));  // what was there is untouched
    // A folder that does not exist fails at add(), naming the file.
    try {
        batch.add(d / "missing" / "x.dcm", "4");
        ADD_FAILURE() << "no error";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find("x.dcm"), std::string::npos) << e.what();
    }
    fs::remove_all(d);
}

TEST(AtomicFileBatch, AFileWrittenInPartsIsPutInPlaceUnderTheNameGivenWithItsBatch) {
    const fs::path d = freshDir("batch_parts");
    {
        AtomicFileBatch batch(2);
        auto part = std::make_unique<AtomicFile>(d / "part0");
        part->write("stre");
        part->write("amed");
        const fs::path temporary = part->temporaryPath();
        EXPECT_TRUE(batch.add(std::move(part), d / "named.dcm").files.empty());
        EXPECT_TRUE(fs::exists(temporary));  // still under its temporary name
        EXPECT_FALSE(fs::exists(d / "named.dcm"));
        EXPECT_FALSE(fs::exists(d / "part0"));
        batch.add(d / "other.dcm", "whole");  // full: the batch flushes
        EXPECT_EQ(batch.commit().files, (std::vector<fs::path>{d / "named.dcm", d / "other.dcm"}));
        EXPECT_FALSE(fs::exists(temporary));
        // A part added but never committed goes with the batch's destruction as a whole file.
        auto last = std::make_unique<AtomicFile>(d / "part1");
        last->write("last");
        batch.add(std::move(last), d / "last.dcm");
    }
    EXPECT_EQ(slurp(d / "named.dcm"), "streamed");
    EXPECT_EQ(slurp(d / "other.dcm"), "whole");
    EXPECT_EQ(slurp(d / "last.dcm"), "last");
    EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 3);  // no temporary left
    fs::remove_all(d);
}

TEST(AtomicFile, OpenOrderFollowsTheOpensAndTheFileSystemIsTheFolders) {
    const fs::path d = freshDir("open_order");
    AtomicFile a(d / "a"), b(d / "b");
    EXPECT_LT(a.openOrder(), b.openOrder());
    struct stat st {};
    ASSERT_EQ(::stat(d.c_str(), &st), 0);
    EXPECT_EQ(a.fileSystem(), st.st_dev);
    fs::remove_all(d);
}
