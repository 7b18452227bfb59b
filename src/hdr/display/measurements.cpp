#include "hdr/display/measurements.h"

#include "hdr/display/characteristic_curve.h"
#include "core/error.h"
#include "core/format_number.h"
#include "core/text_file.h"
#include "core/utf8.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hdrvr {
namespace {

[[noreturn]] void fail(const std::string& origin, int line, const std::string& what) {
    throw InputError("measurements " + origin + (line > 0 ? ", line " + std::to_string(line) : std::string()) + ": " +
                     what);
}

// Whole-token number parse: "12abc" and "" are refused; "nan"/"inf" parse (and are refused later
// with a clearer message).
std::optional<double> number(const std::string& tok) {
    if (tok.empty()) return std::nullopt;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end != tok.c_str() + tok.size() || errno == ERANGE) return std::nullopt;
    return v;
}

std::vector<std::string> tokens(std::string line) {
    for (char& c : line)
        if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string t; in >> t;) out.push_back(t);
    return out;
}

// Editors on Windows start UTF-8 text with a byte order mark; both formats read the same without it.
std::string withoutByteOrderMark(const std::string& text) { return text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3) : text; }

std::string stripComment(const std::string& line) {
    const auto hash = line.find('#');
    return hash == std::string::npos ? line : line.substr(0, hash);
}

// One `ddl value` pair; checks its own values (not the order).
Reading readingFrom(const std::string& origin, int lineNo, const std::string& ddlTok, const std::string& lumTok) {
    const auto d = number(ddlTok);
    if (!d) fail(origin, lineNo, "DDL '" + printableText(ddlTok) + "' is not a number; expected an integer driving level");
    if (!std::isfinite(*d) || *d < 0 || *d != std::floor(*d) || *d > 65535)
        fail(origin, lineNo, "DDL " + printableText(ddlTok) + " is not an integer driving level in 0..65535");
    const auto L = number(lumTok);
    if (!L) fail(origin, lineNo, "luminance '" + printableText(lumTok) + "' is not a number; expected cd/m² >= 0");
    if (std::isnan(*L)) fail(origin, lineNo, "luminance " + lumTok + " is NaN; expected a finite value >= 0 cd/m²");
    if (!std::isfinite(*L)) fail(origin, lineNo, "luminance " + lumTok + " is infinite; expected a finite value >= 0 cd/m²");
    if (*L < 0) fail(origin, lineNo, "luminance " + formatNumber(*L) + " cd/m² is negative; expected a value >= 0 cd/m²");
    return {static_cast<int>(*d), {*L}, lineNo};
}

// Order, count and range checks shared by both formats.
// A plateau at the top: from the first reading after which every reading is within 1 % of the
// peak, and only when the luminance stops increasing there (the display clips; photometer noise
// goes up and down). The plateau's first reading stays as the response's top; the rest move to
// `clipped`.
void moveClippedTop(MeasurementSet& m) {
    const size_t n = m.readings.size();
    if (n < 3) return;
    double peak = 0;
    for (const auto& r : m.readings) peak = std::max(peak, r.emitted.cd_m2);
    size_t k = n;
    while (k > 0 && std::abs(m.readings[k - 1].emitted.cd_m2 - peak) <= 0.01 * peak) --k;
    if (k + 1 >= n) return;  // no plateau of two or more readings
    bool stalls = false;
    for (size_t j = k + 1; j < n; ++j) stalls = stalls || !(m.readings[j].emitted.cd_m2 > m.readings[j - 1].emitted.cd_m2);
    if (!stalls) return;
    m.clipped.assign(m.readings.begin() + long(k + 1), m.readings.end());
    m.readings.resize(k + 1);
}

void checkSet(const MeasurementSet& m) {
    if (m.readings.empty()) fail(m.origin, 0, "no readings found; expected `ddl, cd/m²` pairs");
    if (m.readings.size() == 1)
        fail(m.origin, m.readings[0].line,
             "only one reading (DDL " + std::to_string(m.readings[0].ddl) + "); expected at least 2 (black and peak) for PQ tracking and " +
                 std::to_string(CharacteristicCurve::kMinReadings) + " for a characteristic curve (TG18-LN measures 18)");
    for (size_t i = 0; i < m.readings.size(); ++i) {
        const auto& r = m.readings[i];
        if (r.ddl > m.maxDdl)
            fail(m.origin, r.line,
                 "DDL " + std::to_string(r.ddl) + " is beyond the maximum DDL " + std::to_string(m.maxDdl));
        if (i == 0) continue;
        const auto& p = m.readings[i - 1];
        if (r.ddl <= p.ddl)
            fail(m.origin, r.line,
                 "DDL " + std::to_string(r.ddl) + " does not increase (previous reading, line " +
                     std::to_string(p.line) + ", is DDL " + std::to_string(p.ddl) +
                     "); expected readings in increasing DDL order");
        // One bad reading breaks the order at its own line or at the next one: the line to blame is
        // the one whose removal leaves its neighbours (two back, one ahead) increasing — a spike at p
        // is p's fault, not r's. Where either removal would do, both lines are named.
        if (!(r.emitted.cd_m2 > p.emitted.cd_m2)) {
            const auto increasingWithout = [&](size_t skip) {
                double last = -1;
                for (size_t k = i >= 2 ? i - 2 : 0; k <= std::min(i + 1, m.readings.size() - 1); ++k) {
                    if (k == skip) continue;
                    if (!(m.readings[k].emitted.cd_m2 > last)) return false;
                    last = m.readings[k].emitted.cd_m2;
                }
                return true;
            };
            const bool pAlone = increasingWithout(i - 1), rAlone = increasingWithout(i);
            const std::string pair = formatNumber(r.emitted.cd_m2) + " cd/m² at DDL " + std::to_string(r.ddl) + " is not above " +
                                     formatNumber(p.emitted.cd_m2) + " cd/m² at DDL " + std::to_string(p.ddl);
            if (pAlone && !rAlone)
                fail(m.origin, p.line,
                     "luminance " + formatNumber(p.emitted.cd_m2) + " cd/m² at DDL " + std::to_string(p.ddl) +
                         " is above the readings after it (line " + std::to_string(r.line) + ": " + pair +
                         "); expected a strictly increasing (monotone) response");
            if (pAlone && rAlone)
                fail(m.origin, r.line,
                     "luminance " + pair + " (line " + std::to_string(p.line) + "): one of lines " + std::to_string(p.line) + " and " +
                         std::to_string(r.line) + " is wrong; expected a strictly increasing (monotone) response");
        }
        if (!(r.emitted.cd_m2 > p.emitted.cd_m2))
            fail(m.origin, r.line,
                 "luminance " + formatNumber(r.emitted.cd_m2) + " cd/m² at DDL " + std::to_string(r.ddl) +
                     " is not above " + formatNumber(p.emitted.cd_m2) + " cd/m² at DDL " + std::to_string(p.ddl) + " (line " +
                     std::to_string(p.line) + "); expected a strictly increasing (monotone) response");
    }
}

}  // namespace

int impliedMaxDdl(int lastDdl) {
    for (int n = 1; n <= 16; ++n)
        if (lastDdl <= (1 << n) - 1) return (1 << n) - 1;
    return 65535;
}

int bitsOfMaxDdl(int maxDdl) {
    int bits = 0;
    while (bits < 16 && (1 << bits) - 1 < maxDdl) ++bits;
    return bits;
}

MeasurementSet parseMeasurementsCsv(const std::string& text, const std::string& origin, MonotoneRule rule) {
    MeasurementSet m;
    m.origin = origin;
    std::istringstream in(withoutByteOrderMark(text));
    int lineNo = 0;
    bool sawData = false;
    for (std::string raw; std::getline(in, raw);) {
        ++lineNo;
        const auto t = tokens(stripComment(raw));
        if (t.empty()) continue;
        if (t.size() != 2)
            fail(origin, lineNo, "'" + printableText(raw) + "' has " + std::to_string(t.size()) + " fields; expected `ddl,cd_m2`");
        if (!sawData && !number(t[0]) && !number(t[1])) {  // a header line such as `ddl,cd_m2`
            sawData = true;
            continue;
        }
        sawData = true;
        m.readings.push_back(readingFrom(origin, lineNo, t[0], t[1]));
    }
    m.maxDdl = m.readings.empty() ? 0 : impliedMaxDdl(m.readings.back().ddl);
    if (rule == MonotoneRule::AllowClippedTop) moveClippedTop(m);
    checkSet(m);
    return m;
}

MeasurementSet parseDcmtkCharacteristic(const std::string& text, const std::string& origin, MonotoneRule rule) {
    MeasurementSet m;
    m.origin = origin;
    std::optional<int> maxDdl;
    std::istringstream in(withoutByteOrderMark(text));
    int lineNo = 0;
    for (std::string raw; std::getline(in, raw);) {
        ++lineNo;
        const auto t = tokens(stripComment(raw));
        if (t.empty()) continue;
        if (t.size() != 2)
            fail(origin, lineNo, "'" + printableText(raw) + "' has " + std::to_string(t.size()) +
                                     " fields; expected `max N`, `amb L`, `lum L`, `ord N` or `DDL value`");
        const std::string& key = t[0];
        if (key == "max") {
            const auto v = number(t[1]);
            if (!v || *v != std::floor(*v) || *v < 1 || *v > 65535)
                fail(origin, lineNo, "max '" + printableText(t[1]) + "' is not an integer DDL in 1..65535");
            maxDdl = static_cast<int>(*v);
        } else if (key == "amb") {
            const auto v = number(t[1]);
            if (!v || !std::isfinite(*v) || *v < 0)
                fail(origin, lineNo, "amb '" + printableText(t[1]) + "' is not a finite ambient luminance >= 0 cd/m²");
            m.ambient_cd_m2 = *v;
        } else if (key == "lum") {
            fail(origin, lineNo,
                 "has an illumination (`lum`) line: a hardcopy (printer/scanner) file with optical densities; "
                 "expected a monitor or camera characteristic file in cd/m²");
        } else if (key == "ord") {
            // DCMTK's polynomial-fit order; hdrvr always interpolates monotonically (characteristic_curve.h).
        } else if (key == "count" || key == "xMax" || key == "yMax") {
            fail(origin, lineNo, "has a '" + printableText(key) +
                                     "' line: a DCMTK presentation LUT file, not a characteristic file; expected "
                                     "`max N` and `DDL cd/m²` pairs");
        } else {
            if (!number(key))
                fail(origin, lineNo, "keyword '" + printableText(key) + "' is unknown; expected max, amb, lum, ord or a DDL");
            if (!maxDdl)
                fail(origin, lineNo, "reading before the `max` line; expected `max N` first (as DCMTK requires)");
            m.readings.push_back(readingFrom(origin, lineNo, t[0], t[1]));
        }
    }
    if (!maxDdl) fail(origin, 0, "no `max N` line; expected the maximum DDL before the readings");
    m.maxDdl = *maxDdl;
    if (rule == MonotoneRule::AllowClippedTop) moveClippedTop(m);
    checkSet(m);
    return m;
}

MeasurementSet readMeasurements(const std::filesystem::path& file, MonotoneRule rule) {
    const std::string text = readTextInput(file, "measurements");
    if (file.extension() == ".lut") return parseDcmtkCharacteristic(text, file.string(), rule);
    return parseMeasurementsCsv(text, file.string(), rule);
}

}  // namespace hdrvr
