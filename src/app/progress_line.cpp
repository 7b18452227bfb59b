#include "app/progress_line.h"

#include "core/error.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

namespace hdrvr::app {

ProgressLine::ProgressLine(std::ostream& out, Clock clock, std::chrono::milliseconds interval, size_t columns)
    : out_(out), clock_(std::move(clock)), interval_(interval), columns_(columns) {
    lastDraw_ = stageStart_ = clock_();
}

ProgressLine::~ProgressLine() { clear(); }

std::string ProgressLine::formatDuration(double seconds) {
    const long s = std::isfinite(seconds) && seconds > 0 ? std::lround(seconds) : 0;
    char buf[32];
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

std::string ProgressLine::format(const ProgressReport& r, double elapsed_s) {
    const double f = std::isfinite(r.fraction) ? std::clamp(r.fraction, 0.0, 1.0) : 0.0;
    std::string s(r.stage);
    if (r.total > 0) {
        s += "  " + std::to_string(r.done) + "/" + std::to_string(r.total);
        if (!r.unit.empty()) s += " " + std::string(r.unit);
    }
    char pct[16];
    std::snprintf(pct, sizeof pct, "  %3d %%", static_cast<int>(std::floor(f * 100)));
    s += pct;
    s += "  " + formatDuration(elapsed_s) + " elapsed, ";
    // The rate so far holds for the rest of the stage; before any of it is done there is no rate.
    s += f > 0 ? formatDuration(elapsed_s * (1 - f) / f) : std::string("-:--");
    s += " left";
    return s;
}

void ProgressLine::report(const ProgressReport& r) {
    std::lock_guard lock(mutex_);
    const auto now = clock_();
    if (r.stage != stage_ || r.fraction < lastFraction_) {
        stage_ = r.stage;
        stageStart_ = now;
    }
    lastFraction_ = r.fraction;
    if (r.fraction >= 1 || (r.total > 0 && r.done >= r.total)) {
        eraseLocked();
        return;
    }
    if (now - lastDraw_ < interval_) return;
    lastDraw_ = now;
    std::string text = format(r, std::chrono::duration<double>(now - stageStart_).count());
    if (columns_ > 1 && text.size() > columns_ - 1) text.resize(columns_ - 1);
    out_ << '\r' << text;
    if (text.size() < shownWidth_) out_ << std::string(shownWidth_ - text.size(), ' ');  // what the last one left
    shownWidth_ = std::max(shownWidth_, text.size());
    out_.flush();
}

void ProgressLine::eraseLocked() {
    if (shownWidth_ == 0) return;
    out_ << '\r' << std::string(shownWidth_, ' ') << '\r';
    out_.flush();
    shownWidth_ = 0;
}

void ProgressLine::clear() {
    std::lock_guard lock(mutex_);
    eraseLocked();
}

bool ProgressLine::shown() const {
    std::lock_guard lock(mutex_);
    return shownWidth_ > 0;
}

bool wantProgressLine(bool forced, bool quiet, bool json, bool stderrIsTerminal) {
    if (quiet) return false;
    if (forced) return true;
    return stderrIsTerminal && !json;
}

namespace {

// Written from the signal handler: a lock-free atomic is all a handler may touch.
std::atomic<bool> cancelFlag{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void onCancelSignal(int sig) {
    if (cancelFlag.exchange(true)) {  // asked twice: the work is not listening, end as by default
        std::signal(sig, SIG_DFL);
        std::raise(sig);
    }
}

std::unique_ptr<ProgressLine>& cliLine() {
    static std::unique_ptr<ProgressLine> line;
    return line;
}

}  // namespace

void cancelOnSignals() {
    struct sigaction sa {};
    sa.sa_handler = onCancelSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

bool cancelRequested() { return cancelFlag.load(); }

void throwIfCancelled() {
    if (cancelRequested()) throw Cancelled();
}

void startCliProgress(bool draw) {
    winsize ws{};
    const size_t columns = ::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 ? ws.ws_col : 0;
    if (draw) cliLine() = std::make_unique<ProgressLine>(std::cerr, &std::chrono::steady_clock::now, std::chrono::milliseconds(100), columns);
    else cliLine().reset();
}

ProgressCallback cliProgress() {
    return [](const ProgressReport& r) {
        if (auto& line = cliLine()) line->report(r);
        return !cancelRequested();
    };
}

void clearCliProgress() {
    if (auto& line = cliLine()) line->clear();
}

}  // namespace hdrvr::app
