#pragma once
// Photometer readings of a display: luminance per digital driving level (DDL), as typed into a CSV
// file or as a DCMTK monitor characteristic file (.lut, the format of dcmdspfn/dcmimgle).
//
// CSV: one `ddl,cd_m2` pair per line; an optional header line (`ddl,cd_m2`); `#` starts a comment;
// blank lines are skipped; separators `,`, `;`, tab or spaces.
// DCMTK .lut (see dcmdspfn(1) and the files in /usr/share/dcmtk): `#` comments; keyword lines
// `max N` (maximum DDL, required), `amb L` (reflected ambient luminance in cd/m², optional),
// `lum L` (illumination in cd/m², hardcopy files only) and `ord N` (polynomial order, ignored);
// then `DDL value` pairs. With `lum` the values are optical densities (printer/scanner files);
// hdrvr reads softcopy (monitor/camera) files only and refuses those.
//
// Both readers refuse, naming the file, the line, the value and what was expected: an empty file, a
// single reading, a negative, NaN or infinite luminance, a DDL that is not an integer in 0..max, a DDL
// or luminance that does not increase (readings must be in increasing DDL order with strictly
// increasing luminance), and a DDL beyond `max`.
#include "core/units.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

struct Reading {
    int ddl = 0;
    Luminance emitted;  // as measured with ambient light excluded (PS3.14 L, not L')
    int line = 0;       // 1-based line of the source file (0 when not from a file)
};

struct MeasurementSet {
    std::string origin;               // the file (for messages)
    std::vector<Reading> readings;    // increasing DDL, strictly increasing luminance
    int maxDdl = 0;                   // `max` of a .lut; for CSV the smallest 2^n − 1 >= the last DDL
    std::optional<double> ambient_cd_m2;  // `amb` of a .lut
    // With MonotoneRule::AllowClippedTop: readings at the top that stay at the peak (within 1 %) —
    // a PQ monitor clipping the codes above its peak — moved here from `readings`.
    std::vector<Reading> clipped;
};

enum class MonotoneRule {
    Strict,           // luminance strictly increases with DDL (display calibration)
    AllowClippedTop,  // … except a plateau at the peak, within 1 %, at the top (PQ monitors)
};

// The smallest 2^n − 1 (n = 1..16) that is >= ddl: the driving-level range a CSV implies.
int impliedMaxDdl(int lastDdl);
// The bits n of a driving-level range: the smallest n (0..16) with 2^n − 1 >= maxDdl.
int bitsOfMaxDdl(int maxDdl);

// Parse from text; `origin` names the source in messages. Throw InputError.
MeasurementSet parseMeasurementsCsv(const std::string& text, const std::string& origin,
                                    MonotoneRule rule = MonotoneRule::Strict);
MeasurementSet parseDcmtkCharacteristic(const std::string& text, const std::string& origin,
                                        MonotoneRule rule = MonotoneRule::Strict);

// Read a file; `.lut` is read as a DCMTK characteristic file, anything else as CSV. Throws InputError
// when the file cannot be read or is malformed.
MeasurementSet readMeasurements(const std::filesystem::path& file, MonotoneRule rule = MonotoneRule::Strict);

}  // namespace hdrvr
