#include "dicom/volume_loader.h"

#include "dicom/dcmtk_io.h"
#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#ifdef __linux__
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace hdrvr::dicom {

static_assert(std::endian::native == std::endian::little, "the pixel decoder reads DCMTK's host-order words as little-endian");

namespace {

std::string seriesName(const SeriesInfo& s) {
    std::string n = "series " + std::to_string(s.number) + " '" + s.uid + "'";
    if (s.stack) n += " stack " + std::to_string(s.stack);
    return n;
}

// Sizes `v` to n floats set to `value`. On Linux the storage is first reserved and advised for
// transparent huge pages before it is touched: a 60 MB volume then costs ~30 page faults instead
// of ~15000, which was a third of the load time (perf, Debian 12 with THP in madvise mode).
void allocateVoxels(std::vector<float>& v, size_t n, float value) {
    v.clear();
    v.reserve(n);
#ifdef __linux__
    constexpr uintptr_t kHuge = 2u << 20;
    const auto begin = reinterpret_cast<uintptr_t>(v.data());
    const uintptr_t lo = (begin + kHuge - 1) & ~(kHuge - 1), hi = (begin + n * sizeof(float)) & ~(kHuge - 1);
    if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
    v.assign(n, value);
}

// A volume that cannot be held is refused with the sizes, before it is allocated: the memory this
// process may use is the smaller of the machine's RAM and its address-space limit (ulimit -v).
void checkFitsInMemory(const std::string& name, unsigned long long bytes) {
    unsigned long long limit = ~0ull;
#ifdef __linux__
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0) limit = static_cast<unsigned long long>(pages) * static_cast<unsigned long long>(page);
    rlimit as{};
    if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) limit = std::min<unsigned long long>(limit, as.rlim_cur);
#endif
    if (bytes > limit) {
        const auto gib = [](unsigned long long b) {
            char t[32];
            std::snprintf(t, sizeof t, "%.1f GiB", static_cast<double>(b) / double(1ull << 30));
            return std::string(t);
        };
        throw InputError(name + ": the volume needs " + gib(bytes) + " of memory; this process may use " + gib(limit) +
                         " (RAM, ulimit -v)");
    }
}

std::string fmt(double v, int digits = 2) {
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

// Converts frame `f` of a decoded file into `out` (Rows×Columns floats) using that frame's header.
struct Range {
    float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    void add(const Range& o) { lo = std::min(lo, o.lo), hi = std::max(hi, o.hi); }
};

// Returns the range of the non-padding values written.
template <typename Word>
Range convertWords(const Word* src, size_t n, const StoredPixels& px, const FrameHeader& h, bool invert,
                   std::optional<float> paddingHu, float* out) {
    Range r;
    const double slope = h.rescaleSlope, intercept = h.rescaleIntercept;
    const long long maxStored = px.pixelRepresentation == 1 ? -1 : (1ll << px.bitsStored) - 1;
    const bool hasPad = h.pixelPadding.has_value();
    const long long pad = hasPad ? std::llround(*h.pixelPadding) : 0;
    const float padHu = paddingHu ? *paddingHu : static_cast<float>(static_cast<double>(pad) * slope + intercept);
    for (size_t p = 0; p < n; ++p) {
        Word word;
        std::memcpy(&word, src + p, sizeof(Word));  // little-endian host (static_assert above)
        long long v = storedValue(word, px.bitsStored, px.highBit, px.pixelRepresentation);
        if (hasPad && v == pad) {
            out[p] = padHu;
            continue;
        }
        if (invert) v = px.pixelRepresentation == 1 ? -v - 1 : maxStored - v;
        const float hu = static_cast<float>(static_cast<double>(v) * slope + intercept);
        out[p] = hu;
        r.lo = std::min(r.lo, hu);
        r.hi = std::max(r.hi, hu);
    }
    return r;
}

Range convertFrame(const StoredPixels& px, const uint8_t* bytes, int f, const FrameHeader& h, bool invert,
                   std::optional<float> paddingHu, float* out) {
    const size_t n = static_cast<size_t>(px.rows) * px.columns;
    const size_t bpp = static_cast<size_t>(px.bitsAllocated / 8);
    const uint8_t* src = bytes + static_cast<size_t>(f) * n * bpp;
    if (bpp == 1) return convertWords(src, n, px, h, invert, paddingHu, out);
    if (bpp == 2) return convertWords(reinterpret_cast<const uint16_t*>(src), n, px, h, invert, paddingHu, out);
    return convertWords(reinterpret_cast<const uint32_t*>(src), n, px, h, invert, paddingHu, out);
}

}  // namespace

LoadedVolume loadSeries(const SeriesInfo& s, const LoadOptions& opt) {
    const std::string name = seriesName(s);
    const auto& frames = s.frames;
    const auto& g = s.geometry;
    if (frames.empty()) throw InputError(name + ": no frames to load");
    const FrameHeader& f0 = frames.front();
    for (const auto& f : frames) {
        if (f.rows != f0.rows || f.columns != f0.columns)
            throw InputError(name + ": '" + f.path + "' is " + std::to_string(f.columns) + "×" + std::to_string(f.rows) +
                             ", expected " + std::to_string(f0.columns) + "×" + std::to_string(f0.rows));
        if (f.samplesPerPixel != 1)
            throw InputError(name + ": '" + f.path + "' has SamplesPerPixel " + std::to_string(f.samplesPerPixel) +
                             " (" + f.photometric + "), expected 1 for a CT volume");
    }
    if (f0.rows <= 0 || f0.columns <= 0)
        throw InputError(name + ": Rows×Columns " + std::to_string(f0.rows) + "×" + std::to_string(f0.columns) + " is not an image size");
    const size_t n = frames.size();
    const unsigned long long voxels = static_cast<unsigned long long>(f0.columns) * f0.rows * n;
    if (voxels > opt.maxVoxels)
        throw InputError(name + ": " + std::to_string(f0.columns) + "×" + std::to_string(f0.rows) + "×" + std::to_string(n) + " = " +
                         std::to_string(voxels) + " voxels is over the limit of " + std::to_string(opt.maxVoxels));
    // What the headers claim is checked against what the files hold before anything is allocated:
    // a slice whose Rows/Columns were corrupted to 46000×46000 must not cost 8 GB first.
    for (const auto& f : frames)
        if (!f.encapsulated && f.pixelDataBytes < f.expectedPixelBytes())
            throw InputError(name + ": '" + f.path + "' PixelData has " + std::to_string(f.pixelDataBytes) + " bytes, Rows×Columns×Frames " +
                             std::to_string(f.columns) + "×" + std::to_string(f.rows) + "×" + std::to_string(f.framesInFile) + " at " +
                             std::to_string(f.bitsAllocated) + " bits needs " + std::to_string(f.expectedPixelBytes()));
    checkFitsInMemory(name, voxels * sizeof(float));

    if (n > 1) {
        for (const auto& f : frames)
            if (!f.position || !f.orientation)
                throw InputError(name + ": '" + f.path + "' frame " + std::to_string(f.frame + 1) + " has no " +
                                 (f.position ? "ImageOrientationPatient" : "ImagePositionPatient") +
                                 ": a stack of " + std::to_string(n) + " frames cannot be ordered without it");
        if (!g.hasGeometry) throw InputError(name + ": ImageOrientationPatient is degenerate (row and column cosines parallel or zero)");
        for (size_t k = 0; k < g.gaps.size(); ++k)
            if (!(g.gaps[k] > 1e-4))
                throw InputError(name + ": slices " + std::to_string(k + 1) + " and " + std::to_string(k + 2) + " ('" + frames[k].path +
                                 "', '" + frames[k + 1].path + "') lie at the same position " + fmt(g.along[k]) +
                                 " mm on the normal: zero slice spacing");
    }
    LoadedVolume out;
    LoadReport& rep = out.report;
    rep.sourceSlices = static_cast<int>(n);
    rep.sourcePositions_mm = g.along;
    rep.transferSyntaxes = s.transferSyntaxes;
    rep.headerGantryTiltDeg = f0.gantryTilt;
    for (const auto& w : s.warnings) rep.warnings.push_back(w);

    Volume raw;
    raw.dims = {f0.columns, f0.rows, static_cast<int>(n)};
    raw.modality = s.modality;
    raw.description = s.description;
    const bool ct = s.modality == "CT";
    raw.values_hu = ct;  // a CT modality LUT gives HU (PS3.3 C.8.2.1.1.1); other modalities keep their units
    const bool mono1 = f0.photometric == "MONOCHROME1";
    const bool invert = mono1 && !ct;
    if (mono1)
        rep.warnings.push_back(ct ? "MONOCHROME1: HU come from the modality LUT and are not inverted"
                                  : "MONOCHROME1: stored values inverted so that higher means brighter");
    std::optional<float> paddingHu;
    if (f0.pixelPadding) {
        paddingHu = static_cast<float>(*f0.pixelPadding * f0.rescaleSlope + f0.rescaleIntercept);
        raw.padding = paddingHu;
    }
    {
        std::set<std::pair<double, double>> rescales;
        for (const auto& f : frames) rescales.insert({f.rescaleSlope, f.rescaleIntercept});
        if (rescales.size() > 1)
            rep.warnings.push_back(std::to_string(rescales.size()) + " different RescaleSlope/Intercept pairs: applied per file");
    }
    const bool doTilt = n > 1 && g.tilted && opt.correctTilt;
    const bool doUniform = n > 1 && !g.uniform && opt.resampleUniform && (!g.tilted || opt.correctTilt);
    // A stack that is resampled is decoded slice by slice into srcSlices while the output fills,
    // and source slices are dropped once no output slice needs them: memory stays near the output
    // volume's size. Otherwise frames decode straight into the volume.
    const bool streaming = doTilt || doUniform;
    std::vector<std::vector<float>> srcSlices(streaming ? n : 0);
    if (!streaming) allocateVoxels(raw.hu, voxels, 0.0f);

    // Decode file by file (a multi-frame file once for all its frames), in parallel batches so
    // progress and cancel are checked from this thread.
    std::map<std::string, std::vector<size_t>> byFile;
    std::vector<std::string> order;
    for (size_t k = 0; k < n; ++k) {
        auto& v = byFile[frames[k].path];
        if (v.empty()) order.push_back(frames[k].path);
        v.push_back(k);
    }
    const size_t slice = static_cast<size_t>(f0.columns) * f0.rows;
    std::vector<std::string> errors(order.size());
    std::vector<Range> fileRange(order.size());
    std::vector<size_t> fileOf(n);
    for (size_t i = 0; i < order.size(); ++i)
        for (size_t k : byFile[order[i]]) fileOf[k] = i;
    // Freed source slices are recycled, so streaming touches fresh memory only for the few slices
    // in flight (fresh pages cost a page fault each).
    std::vector<std::vector<float>> spare;
    std::mutex spareMutex;
    const auto destination = [&](size_t k) -> float* {
        if (!streaming) return raw.hu.data() + k * slice;
        {
            std::lock_guard<std::mutex> lock(spareMutex);
            if (!spare.empty()) {
                srcSlices[k] = std::move(spare.back());
                spare.pop_back();
            }
        }
        srcSlices[k].resize(slice);
        return srcSlices[k].data();
    };
    // Decodes files [b, e) of `order` in parallel; throws the first file's error.
    const auto decodeFiles = [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        parallelFor(b, e, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
            for (std::ptrdiff_t i = lo; i < hi; ++i) {
                try {
                    const auto& ks = byFile[order[i]];
                    const FrameHeader& h = frames[ks.front()];
                    visitStoredPixels(order[i], h.expectedPixelBytes() + 16, [&](const StoredPixels& px, const uint8_t* bytes, size_t) {
                        if (px.rows != f0.rows || px.columns != f0.columns)
                            throw InputError("'" + order[i] + "': decoded " + std::to_string(px.columns) + "×" + std::to_string(px.rows) +
                                             ", expected " + std::to_string(f0.columns) + "×" + std::to_string(f0.rows));
                        for (size_t k : ks) {
                            if (frames[k].frame >= px.frames)
                                throw InputError("'" + order[i] + "': frame " + std::to_string(frames[k].frame + 1) + " of " +
                                                 std::to_string(px.frames) + " does not exist");
                            fileRange[i].add(convertFrame(px, bytes, frames[k].frame, frames[k], invert, paddingHu, destination(k)));
                        }
                    });
                } catch (const std::exception& ex) {
                    errors[i] = ex.what();
                }
            }
        });
        for (std::ptrdiff_t i = b; i < e; ++i)
            if (!errors[i].empty()) throw InputError(name + ": " + errors[i]);
    };
    const std::ptrdiff_t files = static_cast<std::ptrdiff_t>(order.size());
    if (!streaming) {
        const std::ptrdiff_t batch = std::max<std::ptrdiff_t>(4, 4 * static_cast<std::ptrdiff_t>(workerCount()));
        for (std::ptrdiff_t b = 0; b < files; b += batch) {
            const std::ptrdiff_t e = std::min(files, b + batch);
            decodeFiles(b, e);
            if (opt.progress && !opt.progress("decode", e, files, "files")) throw Cancelled();
        }
    }

    Range rawRange;
    for (const auto& r : fileRange) rawRange.add(r);

    // Geometry of the stored stack.
    raw.spacing_mm = {g.columnSpacing, g.rowSpacing, n > 1 ? (g.uniform ? g.meanSpacing : g.sliceSpacing) : f0.sliceThickness.value_or(1.0)};
    if (!(raw.spacing_mm[2] > 0)) raw.spacing_mm[2] = 1.0;
    raw.axis = {g.row, g.column, g.normal};
    if (f0.position) raw.origin_mm = *f0.position;
    rep.gantryTiltDeg = g.tilted ? g.tiltDeg : 0.0;

    if (n > 1 && g.tilted && !opt.correctTilt) {
        // Keep the sheared stack: the k axis is the stacking direction, spacing the mean 3-D step.
        const auto& a = *frames.front().position;
        const auto& z = *frames.back().position;
        Vec3 step{(z[0] - a[0]) / static_cast<double>(n - 1), (z[1] - a[1]) / static_cast<double>(n - 1), (z[2] - a[2]) / static_cast<double>(n - 1)};
        const double len = std::sqrt(dot(step, step));
        raw.spacing_mm[2] = len;
        raw.axis[2] = {step[0] / len, step[1] / len, step[2] / len};
        rep.warnings.push_back("gantry tilt " + fmt(g.tiltDeg) + "° not corrected: the volume's axes are not orthogonal");
        if (!g.uniform) rep.warnings.push_back("non-uniform spacing kept (tilt correction off)");
    } else if (!g.uniform && !opt.resampleUniform) {
        rep.warnings.push_back("non-uniform spacing not resampled: slices placed at " + fmt(raw.spacing_mm[2], 4) + " mm steps");
    }

    if (!streaming) {
        out.volume = std::move(raw);
    } else {
        // Resample onto the orthogonal grid (row, column, normal) through the first slice's origin.
        const Vec3 p0 = *frames.front().position;
        std::vector<double> u(n), w(n), sN(n);
        for (size_t k = 0; k < n; ++k) {
            const auto& p = *frames[k].position;
            const Vec3 d{p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]};
            u[k] = doTilt ? dot(d, g.row) : 0.0;
            w[k] = doTilt ? dot(d, g.column) : 0.0;
            sN[k] = g.along[k] - g.along[0];
        }
        const double dx = g.columnSpacing, dy = g.rowSpacing;
        const double uMin = *std::min_element(u.begin(), u.end()), uMax = *std::max_element(u.begin(), u.end()) + (f0.columns - 1) * dx;
        const double wMin = *std::min_element(w.begin(), w.end()), wMax = *std::max_element(w.begin(), w.end()) + (f0.rows - 1) * dy;
        const double extent = sN.back();
        const double dz = doUniform ? g.sliceSpacing : g.meanSpacing;
        const int nk = std::max(2, static_cast<int>(std::lround(extent / dz)) + 1);
        const double dzOut = extent / (nk - 1);
        // Enough columns/rows to hold the whole sheared extent (as dcm2niix: 512 → 600 rows for
        // 54 Philips slices at 18.5°).
        const int ni = static_cast<int>(std::ceil((uMax - uMin) / dx - 1e-6)) + 1;
        const int nj = static_cast<int>(std::ceil((wMax - wMin) / dy - 1e-6)) + 1;
        const unsigned long long outVoxels = static_cast<unsigned long long>(ni) * nj * nk;
        if (outVoxels > opt.maxVoxels)
            throw InputError(name + ": resampled grid " + std::to_string(ni) + "×" + std::to_string(nj) + "×" + std::to_string(nk) +
                             " is over the limit of " + std::to_string(opt.maxVoxels) + " voxels");
        Volume vol;
        vol.dims = {ni, nj, nk};
        vol.spacing_mm = {dx, dy, dzOut};
        vol.axis = {g.row, g.column, g.normal};
        for (int a = 0; a < 3; ++a) vol.origin_mm[a] = p0[a] + uMin * g.row[a] + wMin * g.column[a];
        vol.padding = raw.padding;
        vol.modality = raw.modality;
        vol.values_hu = raw.values_hu;
        vol.description = raw.description;
        // Voxels no source slice covers stay NaN until the data minimum is known, then get it.
        allocateVoxels(vol.hu, outVoxels, std::numeric_limits<float>::quiet_NaN());
        std::vector<long long> filled(static_cast<size_t>(nk), 0);
        std::vector<Range> sliceRange(static_cast<size_t>(nk));
        const int sw = f0.columns, sh = f0.rows;
        // One output row from one source slice: in-plane offsets are whole-slice shifts, so the
        // source x is i + cx for every i (one fractional weight per row) and y is fixed per row.
        const auto sampleRow = [&](size_t src, double cx, double y, float* dst, unsigned char* ok) {
            std::fill(ok, ok + ni, 0);
            if (y < -1e-6 || y > sh - 1 + 1e-6) return;
            const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, std::max(0, sh - 2));
            const int y1 = std::min(y0 + 1, sh - 1);
            const float fy = static_cast<float>(std::clamp(y - y0, 0.0, 1.0));
            const double fl = std::floor(cx + 1e-9);
            const int ix = static_cast<int>(fl);
            const float fx = static_cast<float>(std::clamp(cx - fl, 0.0, 1.0));
            const float* r0 = srcSlices[src].data() + static_cast<size_t>(y0) * static_cast<size_t>(sw);
            const float* r1 = srcSlices[src].data() + static_cast<size_t>(y1) * static_cast<size_t>(sw);
            const int iLo = std::max(0, -ix), iHi = std::min(ni - 1, sw - 1 - ix - (fx > 1e-6f ? 1 : 0));
            for (int i = iLo; i <= iHi; ++i) {
                const int x0 = i + ix, x1 = std::min(x0 + 1, sw - 1);
                const float a00 = r0[x0], a10 = r0[x1], a01 = r1[x0], a11 = r1[x1];
                if (raw.padding && (raw.isPadding(a00) || raw.isPadding(a10) || raw.isPadding(a01) || raw.isPadding(a11))) {
                    // Nearest neighbour next to padding, so padding never blends into tissue.
                    dst[i] = (fy < 0.5f ? r0 : r1)[fx < 0.5f ? x0 : x1];
                } else {
                    dst[i] = (1 - fy) * ((1 - fx) * a00 + fx * a10) + fy * ((1 - fx) * a01 + fx * a11);
                }
                ok[i] = 1;
            }
        };
        const auto resampleSlice = [&](int k) {
            const double z = k * dzOut;
            size_t a = static_cast<size_t>(std::upper_bound(sN.begin(), sN.end(), z) - sN.begin());
            a = a == 0 ? 0 : a - 1;
            if (a >= n - 1) a = n - 2;
            const float t = static_cast<float>(std::clamp((z - sN[a]) / (sN[a + 1] - sN[a]), 0.0, 1.0));
            const double cxA = (uMin - u[a]) / dx, cxB = (uMin - u[a + 1]) / dx;
            std::vector<float> va(static_cast<size_t>(ni)), vb(static_cast<size_t>(ni));
            std::vector<unsigned char> okA(static_cast<size_t>(ni)), okB(static_cast<size_t>(ni));
            float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
            float* slab = vol.hu.data() + static_cast<size_t>(k) * ni * nj;
            for (int j = 0; j < nj; ++j) {
                const double wy = wMin + j * dy;
                // On a source slice (a uniform stack: every output slice) one sample has weight 0.
                if (t < 1 - 1e-6f) sampleRow(a, cxA, (wy - w[a]) / dy, va.data(), okA.data());
                else std::fill(okA.begin(), okA.end(), 0);
                if (t > 1e-6f) sampleRow(a + 1, cxB, (wy - w[a + 1]) / dy, vb.data(), okB.data());
                else std::fill(okB.begin(), okB.end(), 0);
                float* dst = slab + static_cast<size_t>(j) * ni;
                for (int i = 0; i < ni; ++i) {
                    float v;
                    if (okA[i] && okB[i]) {
                        if (raw.padding && (raw.isPadding(va[i]) || raw.isPadding(vb[i]))) v = t < 0.5f ? va[i] : vb[i];
                        else v = (1 - t) * va[i] + t * vb[i];
                    } else if (okA[i] && t < 0.5f) {
                        v = va[i];
                    } else if (okB[i] && t >= 0.5f) {
                        v = vb[i];
                    } else {
                        ++filled[static_cast<size_t>(k)];
                        continue;
                    }
                    dst[i] = v;
                    if (!raw.isPadding(v)) lo = std::min(lo, v), hi = std::max(hi, v);
                }
            }
            sliceRange[static_cast<size_t>(k)] = Range{lo, hi};
        };
        const auto sourceOf = [&](int k) {  // the lower source slice output slice k reads
            size_t a = static_cast<size_t>(std::upper_bound(sN.begin(), sN.end(), k * dzOut) - sN.begin());
            a = a == 0 ? 0 : a - 1;
            return std::min(a, n - 2);
        };
        const int chunk = std::max(1, std::min(nk, static_cast<int>(2 * workerCount())));
        std::vector<size_t> fileUpTo(n);
        for (size_t k = 0; k < n; ++k) fileUpTo[k] = std::max(fileOf[k], k ? fileUpTo[k - 1] : 0);
        std::ptrdiff_t decoded = 0;  // files [0, decoded) are in srcSlices
        size_t released = 0;         // source slices [0, released) are freed
        for (int k0 = 0; k0 < nk; k0 += chunk) {
            const int k1 = std::min(nk, k0 + chunk);
            // Every file holding a slice up to the last one this chunk reads (files of
            // multi-frame series may interleave, hence the prefix maximum).
            const std::ptrdiff_t needFile = static_cast<std::ptrdiff_t>(fileUpTo[sourceOf(k1 - 1) + 1]);
            if (needFile >= decoded) {
                decodeFiles(decoded, needFile + 1);
                decoded = needFile + 1;
            }
            parallelFor(k0, k1, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
                for (std::ptrdiff_t k = b; k < e; ++k) resampleSlice(static_cast<int>(k));
            });
            const size_t keepFrom = k1 < nk ? sourceOf(k1) : n;
            for (; released < keepFrom; ++released)
                if (fileOf[released] < static_cast<size_t>(decoded) && !srcSlices[released].empty())
                    spare.push_back(std::move(srcSlices[released]));  // no decode runs here: no lock needed
            if (opt.progress && !opt.progress("resample", k1, nk, "slices")) throw Cancelled();
        }
        Range decodedRange;
        for (const auto& r : fileRange) decodedRange.add(r);
        const float fill = raw.padding ? *raw.padding : (decodedRange.lo <= decodedRange.hi ? decodedRange.lo : 0.0f);
        parallelFor(0, nk, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
            for (std::ptrdiff_t k = b; k < e; ++k) {
                if (!filled[static_cast<size_t>(k)]) continue;
                float* slab = vol.hu.data() + static_cast<size_t>(k) * ni * nj;
                for (size_t v = 0; v < static_cast<size_t>(ni) * nj; ++v)
                    if (std::isnan(slab[v])) slab[v] = fill;
            }
        });
        for (long long c : filled) rep.fillVoxels += c;
        rawRange = Range{};
        for (const auto& r : sliceRange) rawRange.add(r);
        if (rep.fillVoxels > 0 && !raw.padding) rawRange.add(Range{fill, fill});
        if (doTilt) {
            rep.tiltCorrected = true;
            rep.warnings.push_back("gantry tilt " + fmt(g.tiltDeg) + "° corrected: resampled onto an orthogonal " + std::to_string(ni) +
                                   "×" + std::to_string(nj) + "×" + std::to_string(nk) + " grid, " + std::to_string(rep.fillVoxels) +
                                   " voxels outside the scanned slices set to " + fmt(fill, 1));
        }
        if (doUniform) {
            rep.resampled = true;
            rep.warnings.push_back("non-uniform spacing: resampled linearly along the normal onto " + std::to_string(nk) + " slices at " +
                                   fmt(dzOut, 4) + " mm (from " + std::to_string(n) + " slices)");
        }
        out.volume = std::move(vol);
    }
    rep.huMin = rawRange.lo <= rawRange.hi ? rawRange.lo : 0;
    rep.huMax = rawRange.lo <= rawRange.hi ? rawRange.hi : 0;
    return out;
}

}  // namespace hdrvr::dicom
