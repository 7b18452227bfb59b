#include "render/io/nrrd.h"

#include "core/error.h"
#include "core/output_set.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace hdrvr {

namespace {

std::string trim(std::string s) {
    const auto b = s.find_first_not_of(" \t\r");
    const auto e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// "(1,0,0) (0,1,0) (0,0,1)" → three vectors; "none" entries are not allowed for a 3-D scalar volume.
std::array<std::array<double, 3>, 3> parseDirections(const std::string& text, const std::filesystem::path& path) {
    std::array<std::array<double, 3>, 3> d{};
    size_t pos = 0;
    for (int a = 0; a < 3; ++a) {
        const auto open = text.find('(', pos), close = text.find(')', open);
        if (open == std::string::npos || close == std::string::npos)
            throw InputError("NRRD '" + path.string() + "': 'space directions' needs three vectors, got '" + text + "'");
        std::string inner = text.substr(open + 1, close - open - 1);
        for (char& c : inner)
            if (c == ',') c = ' ';
        std::istringstream in(inner);
        if (!(in >> d[a][0] >> d[a][1] >> d[a][2]))
            throw InputError("NRRD '" + path.string() + "': bad vector in 'space directions': '" + inner + "'");
        pos = close + 1;
    }
    return d;
}

std::array<double, 3> parseVector(const std::string& text, const std::filesystem::path& path) {
    std::string inner = text;
    for (char& c : inner)
        if (c == ',' || c == '(' || c == ')') c = ' ';
    std::istringstream in(inner);
    std::array<double, 3> v{};
    if (!(in >> v[0] >> v[1] >> v[2]))
        throw InputError("NRRD '" + path.string() + "': bad 3-vector '" + text + "'");
    return v;
}

template <typename T>
void convert(const std::vector<char>& raw, bool swap, std::vector<float>& out) {
    const size_t n = out.size();
    for (size_t i = 0; i < n; ++i) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, raw.data() + i * sizeof(T), sizeof(T));
        if (swap)
            for (size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
        T v;
        std::memcpy(&v, b, sizeof(T));
        out[i] = static_cast<float>(v);
    }
}

}  // namespace

void writeNrrd(const std::filesystem::path& path, const Volume& v, const ProgressCallback& progress) {
    if (v.hu.size() != v.voxelCount())
        throw InputError("volume for NRRD '" + path.string() + "': " + std::to_string(v.hu.size()) +
                         " voxels, expected " + std::to_string(v.voxelCount()) + " from its dims");
    std::ostringstream h;
    h.precision(17);
    h << "NRRD0004\n# written by hdrvr; values in HU (or raw units), geometry in mm, LPS\n"
      << "type: float\ndimension: 3\nspace: left-posterior-superior\n"
      << "sizes: " << v.dims[0] << " " << v.dims[1] << " " << v.dims[2] << "\nspace directions:";
    for (int a = 0; a < 3; ++a)
        h << " (" << v.axis[a][0] * v.spacing_mm[a] << "," << v.axis[a][1] * v.spacing_mm[a] << ","
          << v.axis[a][2] * v.spacing_mm[a] << ")";
    h << "\nkinds: domain domain domain\nendian: little\nencoding: raw\n"
      << "space origin: (" << v.origin_mm[0] << "," << v.origin_mm[1] << "," << v.origin_mm[2] << ")\n";
    if (v.padding) h << "hdrvr_padding:=" << *v.padding << "\n";
    if (!v.modality.empty()) h << "modality:=" << v.modality << "\n";
    if (v.values_hu) h << "hdrvr_units:=HU\n";
    h << "\n";
    static_assert(std::endian::native == std::endian::little, "NRRD writer assumes a little-endian host");
    AtomicFile out(path);
    out.write(h.str());
    // In parts, so a cancel is heard within a fraction of a second even for a large volume.
    const std::string_view data(reinterpret_cast<const char*>(v.hu.data()), v.hu.size() * sizeof(float));
    constexpr size_t kPart = size_t(8) << 20;
    const auto total = static_cast<std::int64_t>(data.size());
    for (size_t at = 0; at < data.size(); at += kPart) {
        if (progress && !progress("write", static_cast<std::int64_t>(at), total, "bytes")) throw Cancelled();
        out.write(data.substr(at, kPart));
    }
    if (progress && !progress("write", total, total, "bytes")) throw Cancelled();
    out.commit();
}

Volume readNrrd(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot open NRRD '" + path.string() + "'");
    std::string line;
    std::getline(in, line);
    if (line.rfind("NRRD000", 0) != 0)
        throw InputError("'" + path.string() + "' is not a NRRD file (first line '" + line.substr(0, 16) + "')");
    std::map<std::string, std::string> fields, keys;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) break;
        if (line[0] == '#') continue;
        if (const auto kv = line.find(":="); kv != std::string::npos) {
            keys[trim(line.substr(0, kv))] = trim(line.substr(kv + 2));
            continue;
        }
        const auto c = line.find(':');
        if (c == std::string::npos) continue;
        fields[trim(line.substr(0, c))] = trim(line.substr(c + 1));
    }
    const auto need = [&](const std::string& k) -> const std::string& {
        const auto it = fields.find(k);
        if (it == fields.end()) throw InputError("NRRD '" + path.string() + "': field '" + k + "' is missing");
        return it->second;
    };
    if (need("dimension") != "3")
        throw InputError("NRRD '" + path.string() + "': dimension " + fields["dimension"] + ", expected 3");
    Volume v;
    {
        std::istringstream s(need("sizes"));
        if (!(s >> v.dims[0] >> v.dims[1] >> v.dims[2]) || v.dims[0] <= 0 || v.dims[1] <= 0 || v.dims[2] <= 0)
            throw InputError("NRRD '" + path.string() + "': bad sizes '" + fields["sizes"] + "'");
        if (v.voxelCount() > (size_t{1} << 32))
            throw InputError("NRRD '" + path.string() + "': " + std::to_string(v.voxelCount()) +
                             " voxels is more than the 2^32 supported");
    }
    const std::string enc = need("encoding");
    if (enc != "raw") throw InputError("NRRD '" + path.string() + "': encoding '" + enc + "' not supported, expected raw");
    const std::string type = need("type");
    struct TypeInfo { size_t bytes; int code; };
    static const std::map<std::string, TypeInfo> types = {
        {"int8", {1, 0}}, {"signed char", {1, 0}}, {"uint8", {1, 1}}, {"uchar", {1, 1}}, {"unsigned char", {1, 1}},
        {"int16", {2, 2}}, {"short", {2, 2}}, {"signed short", {2, 2}}, {"uint16", {2, 3}}, {"ushort", {2, 3}},
        {"unsigned short", {2, 3}}, {"int32", {4, 4}}, {"int", {4, 4}}, {"uint32", {4, 5}}, {"uint", {4, 5}},
        {"unsigned int", {4, 5}}, {"float", {4, 6}}, {"double", {8, 7}}};
    const auto t = types.find(type);
    if (t == types.end()) throw InputError("NRRD '" + path.string() + "': type '" + type + "' not supported");
    const bool big = fields.count("endian") && fields["endian"] == "big";
    const bool swap = t->second.bytes > 1 && (big != (std::endian::native == std::endian::big));

    if (fields.count("space directions")) {
        const auto d = parseDirections(fields["space directions"], path);
        for (int a = 0; a < 3; ++a) {
            const double len = std::sqrt(d[a][0] * d[a][0] + d[a][1] * d[a][1] + d[a][2] * d[a][2]);
            if (!(len > 0)) throw InputError("NRRD '" + path.string() + "': zero space direction on axis " + std::to_string(a));
            v.spacing_mm[a] = len;
            for (int c = 0; c < 3; ++c) v.axis[a][c] = d[a][c] / len;
        }
    } else if (fields.count("spacings")) {
        v.spacing_mm = parseVector(fields["spacings"], path);
    }
    if (fields.count("space origin")) v.origin_mm = parseVector(fields["space origin"], path);
    if (keys.count("hdrvr_padding")) v.padding = std::stof(keys["hdrvr_padding"]);
    if (keys.count("modality")) v.modality = keys["modality"];
    v.values_hu = keys.count("hdrvr_units") && keys["hdrvr_units"] == "HU";

    // Data: attached, one detached file, a printf pattern "name.%d min max step", or "LIST"
    // followed by one file name per line (NRRD0004 "data file").
    std::vector<std::filesystem::path> parts;
    if (fields.count("data file") || fields.count("datafile")) {
        const std::string spec = fields.count("data file") ? fields["data file"] : fields["datafile"];
        if (spec.rfind("LIST", 0) == 0) {
            while (std::getline(in, line)) {
                line = trim(line);
                if (!line.empty()) parts.push_back(path.parent_path() / line);
            }
        } else if (spec.find('%') != std::string::npos) {
            std::istringstream f(spec);
            std::string pattern;
            long first = 0, last = 0, step = 1;
            f >> pattern;
            // The pattern goes to snprintf: allow exactly one %d conversion (optionally %0Nd / %Nd).
            const auto pct = pattern.find('%');
            size_t e = pct + 1;
            while (e < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[e]))) ++e;
            const bool oneIntConversion = pct != std::string::npos && e < pattern.size() && pattern[e] == 'd' &&
                                          pattern.find('%', pct + 1) == std::string::npos && e - pct <= 4;
            if (!(f >> first >> last >> step) || !oneIntConversion || step == 0 || (last - first) / step < 0 ||
                (last - first) / step > 100000)
                throw InputError("NRRD '" + path.string() + "': bad 'data file' pattern '" + spec +
                                 "', expected 'name%d first last step'");
            for (long k = first; step > 0 ? k <= last : k >= last; k += step) {
                char name[1024];
                std::snprintf(name, sizeof name, pattern.c_str(), static_cast<int>(k));
                parts.push_back(path.parent_path() / name);
            }
        } else {
            parts.push_back(path.parent_path() / spec);
        }
    }
    // What the header claims is compared with the bytes present before anything is allocated: a header
    // of 1600³ floats beside 4 KiB of data is a bad file, not a 16 GB allocation.
    const size_t needBytes = v.voxelCount() * t->second.bytes;
    std::uintmax_t present = 0;
    if (parts.empty()) {
        const auto here = in.tellg();
        std::error_code ec;
        const std::uintmax_t size = std::filesystem::file_size(path, ec);
        if (!ec && here >= 0) present = size - static_cast<std::uintmax_t>(here);
    } else {
        for (const auto& part : parts) {
            std::error_code ec;
            const std::uintmax_t size = std::filesystem::file_size(part, ec);
            if (ec) throw InputError("NRRD '" + path.string() + "': cannot open data file '" + part.string() + "' (" + ec.message() + ")");
            present += size;
        }
    }
    if (present < needBytes)
        throw InputError("NRRD '" + path.string() + "': header claims " + std::to_string(v.dims[0]) + "x" +
                         std::to_string(v.dims[1]) + "x" + std::to_string(v.dims[2]) + " " + type + " voxels (" +
                         std::to_string(needBytes) + " bytes), the data holds " + std::to_string(present) + " bytes");
    std::vector<char> raw(needBytes);
    size_t got = 0;
    if (parts.empty()) {
        in.read(raw.data(), static_cast<std::streamsize>(raw.size()));
        got = static_cast<size_t>(in.gcount());
    } else {
        for (const auto& part : parts) {
            std::ifstream d(part, std::ios::binary);
            if (!d) throw InputError("NRRD '" + path.string() + "': cannot open data file '" + part.string() + "'");
            d.read(raw.data() + got, static_cast<std::streamsize>(raw.size() - got));
            got += static_cast<size_t>(d.gcount());
        }
    }
    if (got != raw.size())
        throw InputError("NRRD '" + path.string() + "': data has " + std::to_string(got) + " bytes, expected " +
                         std::to_string(raw.size()));
    v.hu.resize(v.voxelCount());
    switch (t->second.code) {
        case 0: convert<int8_t>(raw, swap, v.hu); break;
        case 1: convert<uint8_t>(raw, swap, v.hu); break;
        case 2: convert<int16_t>(raw, swap, v.hu); break;
        case 3: convert<uint16_t>(raw, swap, v.hu); break;
        case 4: convert<int32_t>(raw, swap, v.hu); break;
        case 5: convert<uint32_t>(raw, swap, v.hu); break;
        case 6: convert<float>(raw, swap, v.hu); break;
        default: convert<double>(raw, swap, v.hu); break;
    }
    for (size_t i = 0; i < v.hu.size(); ++i)
        if (!(std::abs(v.hu[i]) <= kMaxVolumeValue))
            throw InputError("NRRD '" + path.string() + "': voxel (" + std::to_string(i % size_t(v.dims[0])) + ", " +
                             std::to_string(i / size_t(v.dims[0]) % size_t(v.dims[1])) + ", " +
                             std::to_string(i / (size_t(v.dims[0]) * size_t(v.dims[1]))) + ") is " +
                             std::to_string(v.hu[i]) + "; expected a finite value within ±1e12");
    return v;
}

}  // namespace hdrvr
