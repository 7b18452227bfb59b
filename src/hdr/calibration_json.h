#pragma once
// Calibration results as JSON (part of hdrvr_hdr_io): the conformance report (report.json) and the
// session record kept in a QA history file — JSON Lines, one session per line, appended, so a site's
// history is a plain text file that grows and that any tool can read line by line.
#include "hdr/calibration.h"
#include "hdr/conformance.h"
#include "hdr/pq_calibration.h"

#include <filesystem>
#include <string>

namespace hdrvr {

// One JSON object: pass, max_deviation_percent, luminance_ratio, jnd_steps, the rules used, every
// step; with `predicted`, a "calibrated_prediction" object of the same shape.
std::string conformanceReportToJson(const ConformanceReport& measured, const ConformanceReport* predicted = nullptr);

// PQ tracking report: pass, max_error_jnd, mean_error_jnd, max_error_percent, clipped, every point;
// with `corrected`, a "corrected_prediction" object of the same shape.
std::string pqTrackingReportToJson(const PqTrackingReport& measured, const PqTrackingReport* corrected = nullptr);

// One line of compact JSON (no newline): date, display, serial, readings, result.
std::string sessionRecordToJson(const SessionRecord& record);

// Appends the record as one line to `history` (created if missing, folders included). Throws Error
// naming the file when it cannot be written.
void appendSessionRecord(const std::filesystem::path& history, const SessionRecord& record);

}  // namespace hdrvr
