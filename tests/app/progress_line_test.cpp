// The CLI's progress line on a given stream with a clock the test moves: what it draws, how often,
// and that it leaves a clean line.
#include "app/progress_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

using hdrvr::ProgressReport;
using hdrvr::app::ProgressLine;
using namespace std::chrono_literals;

namespace {

struct FakeClock {
    std::chrono::steady_clock::time_point now{};
    ProgressLine::Clock clock() {
        return [this] { return now; };
    }
};

size_t count(const std::string& s, char c) { return static_cast<size_t>(std::count(s.begin(), s.end(), c)); }

// What a terminal shows after `s`: the text after the last '\r', laid over what was there.
std::string visible(const std::string& s) {
    std::string line;
    size_t col = 0;
    for (char c : s) {
        if (c == '\r') {
            col = 0;
            continue;
        }
        if (col < line.size()) line[col] = c;
        else line.push_back(c);
        ++col;
    }
    return line;
}

std::string trimRight(std::string s) {
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

}  // namespace

TEST(ProgressLine, FormatsStageCountsPercentElapsedAndLeft) {
    EXPECT_EQ(ProgressLine::format(ProgressReport::counted("decode", 128, 512, "files"), 3.0),
              "decode  128/512 files   25 %  0:03 elapsed, 0:09 left");
    EXPECT_EQ(ProgressLine::format(ProgressReport::fractionOf("render", 0.5), 61.0), "render   50 %  1:01 elapsed, 1:01 left");
    // Nothing done yet: no rate, so no estimate.
    EXPECT_EQ(ProgressLine::format(ProgressReport::counted("scan", 0, 10, "files"), 0.4), "scan  0/10 files    0 %  0:00 elapsed, -:-- left");
    // Out-of-range fractions are shown clamped, never as garbage.
    EXPECT_NE(ProgressLine::format(ProgressReport::fractionOf("x", 7.0), 1).find("100 %"), std::string::npos);
    EXPECT_NE(ProgressLine::format(ProgressReport::fractionOf("x", -1.0), 1).find("  0 %"), std::string::npos);
    EXPECT_NE(ProgressLine::format(ProgressReport::fractionOf("x", std::nan("")), 1).find("  0 %"), std::string::npos);
}

TEST(ProgressLine, FormatsDurations) {
    struct Row {
        double s;
        const char* text;
    };
    for (const Row& r : {Row{0, "0:00"}, Row{0.4, "0:00"}, Row{59.4, "0:59"}, Row{59.6, "1:00"}, Row{61, "1:01"},
                         Row{3599, "59:59"}, Row{3661, "1:01:01"}, Row{-5, "0:00"}, Row{std::nan(""), "0:00"},
                         Row{std::numeric_limits<double>::infinity(), "0:00"}})
        EXPECT_EQ(ProgressLine::formatDuration(r.s), r.text) << "seconds " << r.s;
}

TEST(ProgressLine, ShowsNothingForWorkShorterThanOneInterval) {
    FakeClock t;
    std::ostringstream out;
    {
        ProgressLine line(out, t.clock(), 100ms);
        for (int i = 0; i <= 9; ++i) {
            t.now += 9ms;
            line.report(ProgressReport::counted("scan", i, 9, "files"));
        }
    }
    EXPECT_EQ(out.str(), "");
}

TEST(ProgressLine, RedrawsInPlaceAtMostOncePerInterval) {
    FakeClock t;
    std::ostringstream out;
    ProgressLine line(out, t.clock(), 100ms);
    // 2 s of work reported every millisecond.
    for (int i = 0; i < 2000; ++i) {
        t.now += 1ms;
        line.report(ProgressReport::counted("render", i, 2000, "tiles"));
    }
    const size_t draws = count(out.str(), '\r');
    EXPECT_GE(draws, 19u);
    EXPECT_LE(draws, 20u);
    EXPECT_EQ(count(out.str(), '\n'), 0u);
    EXPECT_TRUE(line.shown());
    EXPECT_EQ(trimRight(visible(out.str())), "render  1999/2000 tiles   99 %  0:02 elapsed, 0:00 left");
}

TEST(ProgressLine, ErasesWhenTheStageCompletesAndPadsShorterText) {
    FakeClock t;
    std::ostringstream out;
    ProgressLine line(out, t.clock(), 100ms);
    t.now += 150ms;
    line.report(ProgressReport::counted("decode", 1, 1000, "files"));
    const std::string first = out.str();
    ASSERT_EQ(first.front(), '\r');
    t.now += 150ms;
    line.report(ProgressReport::fractionOf("scan", 0.5));  // shorter: the rest of the old line is blanked
    EXPECT_EQ(trimRight(visible(out.str())), "scan   50 %  0:00 elapsed, 0:00 left");
    EXPECT_GE(visible(out.str()).size(), first.size() - 1);
    t.now += 1ms;
    line.report(ProgressReport::fractionOf("scan", 1.0));
    EXPECT_FALSE(line.shown());
    EXPECT_EQ(trimRight(visible(out.str())), "");
    EXPECT_EQ(out.str().back(), '\r');  // the cursor is back at the start of a blank line
    const size_t before = out.str().size();
    line.clear();  // nothing shown: nothing written
    EXPECT_EQ(out.str().size(), before);
}

TEST(ProgressLine, NeverWiderThanTheTerminal) {
    FakeClock t;
    std::ostringstream out;
    ProgressLine line(out, t.clock(), 100ms, 30);
    t.now += 200ms;
    line.report(ProgressReport::counted("bench accuracy", 12, 123, "measurements"));
    EXPECT_EQ(out.str(), "\rbench accuracy  12/123 measur");  // 29 columns: the cursor stays on the line
}

TEST(ProgressLine, ClearAndDestructionLeaveABlankLine) {
    FakeClock t;
    std::ostringstream out;
    {
        ProgressLine line(out, t.clock(), 100ms);
        t.now += 200ms;
        line.report(ProgressReport::counted("write", 3, 1024, "slices"));
        EXPECT_TRUE(line.shown());
        EXPECT_NE(out.str().find("write  3/1024 slices"), std::string::npos);
    }  // failed or cancelled work: the line goes when its owner does
    EXPECT_EQ(trimRight(visible(out.str())), "");
    EXPECT_EQ(out.str().back(), '\r');
}

TEST(ProgressLine, ElapsedAndLeftAreOfTheCurrentStage) {
    FakeClock t;
    std::ostringstream out;
    ProgressLine line(out, t.clock(), 100ms);
    t.now += 10s;
    line.report(ProgressReport::counted("scan", 99, 100, "files"));
    line.report(ProgressReport::counted("scan", 100, 100, "files"));
    line.report(ProgressReport::counted("decode", 0, 100, "files"));  // a new stage starts its clock
    t.now += 2s;
    line.report(ProgressReport::counted("decode", 50, 100, "files"));
    EXPECT_EQ(trimRight(visible(out.str())), "decode  50/100 files   50 %  0:02 elapsed, 0:02 left");
    // The same stage again (the next render of a benchmark): the fraction falls, the clock restarts.
    t.now += 1s;
    line.report(ProgressReport::fractionOf("decode", 0.1));
    t.now += 1s;
    line.report(ProgressReport::fractionOf("decode", 0.2));
    EXPECT_EQ(trimRight(visible(out.str())), "decode   20 %  0:01 elapsed, 0:04 left");
}

TEST(ProgressLine, WantedOnATerminalOrWhenForcedNeverWhenQuiet) {
    using hdrvr::app::wantProgressLine;
    // forced, quiet, json, terminal
    EXPECT_TRUE(wantProgressLine(false, false, false, true));
    EXPECT_FALSE(wantProgressLine(false, false, false, false));  // a pipe or a log
    EXPECT_FALSE(wantProgressLine(false, false, true, true));    // --json keeps stderr quiet too
    EXPECT_TRUE(wantProgressLine(true, false, false, false));
    EXPECT_TRUE(wantProgressLine(true, false, true, false));
    EXPECT_FALSE(wantProgressLine(false, true, false, true));
    EXPECT_FALSE(wantProgressLine(true, true, false, true));  // --quiet wins
}
