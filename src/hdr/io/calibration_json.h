#pragma once
// Calibration results as JSON (part of hdrvr_hdr_io): the conformance report (report.json) and the
// session record kept in a QA history file — JSON Lines, one session per line, appended, so a site's
// history is a plain text file that grows and that any tool can read line by line.
#include "hdr/calibration/calibration.h"
#include "hdr/calibration/conformance.h"
#include "hdr/calibration/pq_calibration.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

// One JSON object: pass, max_deviation_percent, luminance_ratio, jnd_steps, the rules used, every
// step; with `predicted`, a "calibrated_prediction" object of the same shape.
std::string conformanceReportToJson(const ConformanceReport& measured, const ConformanceReport* predicted = nullptr);

// PQ tracking report: pass, max_error_jnd, mean_error_jnd, max_error_percent, clipped, every point;
// with `corrected`, a "corrected_prediction" object of the same shape.
std::string pqTrackingReportToJson(const PqTrackingReport& measured, const PqTrackingReport* corrected = nullptr);

// One line of compact JSON (no newline): date, display, serial, class, readings, result, profile,
// and the software that ran the session ("hdrvr").
std::string sessionRecordToJson(const SessionRecord& record);

// Appends the record as one line to `history` (created if missing, folders included). Throws
// OutputError naming the file when it cannot be written.
void appendSessionRecord(const std::filesystem::path& history, const SessionRecord& record);

// One session of a QA history as read back: what a history list shows.
struct SessionHistoryEntry {
    int line = 0;  // 1-based line in the history file
    std::string date, displayName;
    std::optional<std::string> serial;
    std::string displayClass;           // "primary", "secondary" or empty when not recorded
    std::optional<bool> pass;           // result.pass
    std::optional<double> maxDeviationPercent;  // result.gsdf.max_deviation_percent
    std::vector<Reading> readings;
    std::string profile, software;
};
struct SessionHistory {
    std::vector<SessionHistoryEntry> entries;  // in file order (oldest first)
    std::vector<std::string> problems;         // lines that are not session records, each naming its line
};

// Reads a QA history written by appendSessionRecord. A missing file is an empty history; a line that
// is not a session record is skipped and named in `problems` (a damaged line must not hide the rest
// of a site's history). Throws Error when the file exists but cannot be read.
SessionHistory readSessionHistory(const std::filesystem::path& history);

}  // namespace hdrvr
