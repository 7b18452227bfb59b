#include "hdr/io/image_io.h"

#include "core/error.h"
#include "core/output_set.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticities.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStdIO.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <system_error>

namespace hdrvr {
namespace fs = std::filesystem;

ExrImage readExr(const fs::path& file) {
    ExrImage out;
    try {
        Imf::InputFile in(file.string().c_str());
        const Imf::Header& h = in.header();
        const auto dw = h.dataWindow();
        const int w = dw.max.x - dw.min.x + 1, ht = dw.max.y - dw.min.y + 1;
        if (w <= 0 || ht <= 0) throw InputError("EXR " + file.string() + ": empty data window");
        const Imf::ChannelList& ch = h.channels();
        const bool hasY = ch.findChannel("Y") != nullptr;
        const bool hasRgb = ch.findChannel("R") && ch.findChannel("G") && ch.findChannel("B");
        if (!hasY && !hasRgb) {
            std::string names;
            for (auto it = ch.begin(); it != ch.end(); ++it) names += std::string(names.empty() ? "" : ", ") + it.name();
            throw InputError("EXR " + file.string() + ": has channels [" + names +
                             "]; expected a luminance channel 'Y' or 'R', 'G', 'B'");
        }
        out.luminance = Image(w, ht, 1);
        out.hadY = hasY;
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(float);
        // Slices are addressed relative to the data window's origin.
        const auto base = [&](float* p, int channels) {
            return reinterpret_cast<char*>(p) - (static_cast<ptrdiff_t>(dw.min.y) * w + dw.min.x) * channels * xs;
        };
        if (hasY) {
            fb.insert("Y", Imf::Slice(Imf::FLOAT, base(out.luminance.data.data(), 1), xs, xs * w));
        }
        if (hasRgb) {
            out.rgb = Image(w, ht, 3);
            char* b = base(out.rgb.data.data(), 3);
            fb.insert("R", Imf::Slice(Imf::FLOAT, b, 3 * xs, 3 * xs * w));
            fb.insert("G", Imf::Slice(Imf::FLOAT, b + xs, 3 * xs, 3 * xs * w));
            fb.insert("B", Imf::Slice(Imf::FLOAT, b + 2 * xs, 3 * xs, 3 * xs * w));
        }
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);

        if (!hasY) {
            // Luminance is the Y row of the file's RGB→XYZ matrix (Rec. 709 primaries by default).
            Imf::Chromaticities c;
            if (Imf::hasChromaticities(h)) c = Imf::chromaticities(h);
            const Imath::M44f m = Imf::RGBtoXYZ(c, 1.0f);
            const float wr = m[0][1], wg = m[1][1], wb = m[2][1];
            for (size_t i = 0; i < out.luminance.pixels(); ++i)
                out.luminance.data[i] = wr * out.rgb.data[3 * i] + wg * out.rgb.data[3 * i + 1] + wb * out.rgb.data[3 * i + 2];
        }
        if (Imf::hasWhiteLuminance(h)) {
            const float s = Imf::whiteLuminance(h);  // cd/m² of RGB (1, 1, 1)
            if (std::isfinite(s) && s > 0 && s != 1.0f)
                for (float& v : out.luminance.data) v *= s;
        }
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError("EXR " + file.string() + ": cannot be read (" + e.what() + ")");
    }
    return out;
}

void writeExr(const fs::path& file, const Image& luminance, const Image* rgb) {
    if (luminance.width < 1 || luminance.height < 1 || luminance.channels != 1)
        throw Error("cannot write " + file.string() + ": luminance image is " + std::to_string(luminance.width) + "x" +
                    std::to_string(luminance.height) + "x" + std::to_string(luminance.channels) +
                    "; expected at least 1x1 with one channel");
    if (rgb && (rgb->width != luminance.width || rgb->height != luminance.height || rgb->channels != 3))
        throw Error("cannot write " + file.string() + ": RGB image does not match the luminance image");
    // Encoded in memory and written with checked writes (writeFileAtomically): a full disk is then
    // reported with the system's reason, not as a failed seek inside the encoder.
    std::string bytes;
    try {
        Imf::Header h(luminance.width, luminance.height);
        h.channels().insert("Y", Imf::Channel(Imf::FLOAT));
        // One unit is one cd/m² (OpenEXR's whiteLuminance: luminance of RGB (1,1,1) / Y = 1).
        Imf::addWhiteLuminance(h, 1.0f);
        Imf::addChromaticities(h, Imf::Chromaticities());
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(float);
        fb.insert("Y", Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(luminance.data.data())), xs,
                                  xs * luminance.width));
        if (rgb) {
            h.channels().insert("R", Imf::Channel(Imf::FLOAT));
            h.channels().insert("G", Imf::Channel(Imf::FLOAT));
            h.channels().insert("B", Imf::Channel(Imf::FLOAT));
            char* b = const_cast<char*>(reinterpret_cast<const char*>(rgb->data.data()));
            fb.insert("R", Imf::Slice(Imf::FLOAT, b, 3 * xs, 3 * xs * rgb->width));
            fb.insert("G", Imf::Slice(Imf::FLOAT, b + xs, 3 * xs, 3 * xs * rgb->width));
            fb.insert("B", Imf::Slice(Imf::FLOAT, b + 2 * xs, 3 * xs, 3 * xs * rgb->width));
        }
        Imf::StdOSStream stream;
        {
            Imf::OutputFile out(stream, h);  // completes the file (its offset table) when destroyed
            out.setFrameBuffer(fb);
            out.writePixels(luminance.height);
        }
        bytes = stream.str();
    } catch (const std::exception& e) {
        throw OutputError("cannot encode " + file.string() + " as EXR: " + e.what());
    }
    writeFileAtomically(file, bytes);
}

namespace {

template <typename T>
void writePng(const fs::path& file, int width, int height, int channels, const std::vector<T>& data, int bitDepth,
              const PngExtras& extras = {}) {
    if (width < 1 || height < 1 || (channels != 1 && channels != 3) ||
        data.size() != static_cast<size_t>(width) * height * channels)
        throw Error("cannot write " + file.string() + ": PNG of " + std::to_string(width) + "x" + std::to_string(height) +
                    "x" + std::to_string(channels) + " does not match " + std::to_string(data.size()) + " samples");
    // Encoded in memory, then written with checked writes (writeFileAtomically), for the same reason
    // as the EXR: libpng's own file writing reports a full disk as "Write Error".
    std::string bytes;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        throw OutputError("cannot encode " + file.string() + " as PNG: libpng failed to start");
    }
    std::vector<png_byte> row(static_cast<size_t>(width) * channels * sizeof(T));
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw OutputError("cannot encode " + file.string() + " as PNG: libpng error");
    }
    png_set_write_fn(
        png, &bytes,
        [](png_structp p, png_bytep part, png_size_t n) {
            static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(part), n);
        },
        [](png_structp) {});
    png_set_IHDR(png, info, width, height, bitDepth, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 3);
    if (extras.significant_bits > 0) {
        png_color_8 sig{};
        sig.gray = sig.red = sig.green = sig.blue = static_cast<png_byte>(extras.significant_bits);
        png_set_sBIT(png, info, &sig);
    }
    png_write_info(png, info);
    // After IHDR (and sBIT), before the first IDAT: where cICP, mDCv and cLLi belong.
    // png_write_chunk frames the data with its length and CRC.
    for (const auto& c : extras.ancillary)
        png_write_chunk(png, reinterpret_cast<png_const_bytep>(c.type.c_str()), c.data.data(), c.data.size());
    for (int y = 0; y < height; ++y) {
        const T* src = data.data() + static_cast<size_t>(y) * width * channels;
        for (size_t i = 0; i < static_cast<size_t>(width) * channels; ++i) {
            if constexpr (sizeof(T) == 1) {
                row[i] = src[i];
            } else {  // PNG stores 16-bit samples big-endian
                row[2 * i] = static_cast<png_byte>(src[i] >> 8);
                row[2 * i + 1] = static_cast<png_byte>(src[i] & 0xff);
            }
        }
        png_write_row(png, row.data());
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    writeFileAtomically(file, bytes);
}

}  // namespace

void writePng8(const fs::path& file, int width, int height, int channels, const std::vector<std::uint8_t>& data) {
    writePng(file, width, height, channels, data, 8);
}

void writePng16(const fs::path& file, int width, int height, int channels, const std::vector<std::uint16_t>& data,
                const PngExtras& extras) {
    for (const auto& c : extras.ancillary)
        if (c.type.size() != 4 || !std::islower(static_cast<unsigned char>(c.type[0])))
            throw Error("cannot write " + file.string() + ": '" + c.type + "' is not an ancillary chunk type");
    if (extras.significant_bits < 0 || extras.significant_bits > 16)
        throw Error("cannot write " + file.string() + ": " + std::to_string(extras.significant_bits) + " significant bits (expected 0 … 16)");
    writePng(file, width, height, channels, data, 16, extras);
}

PngImage readPng(const fs::path& file) {
    std::unique_ptr<FILE, int (*)(FILE*)> fp(std::fopen(file.string().c_str(), "rb"), &std::fclose);
    if (!fp) throw InputError("cannot read " + file.string() + ": cannot open the file");
    png_byte sig[8];
    if (std::fread(sig, 1, 8, fp.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
        throw InputError("cannot read " + file.string() + ": not a PNG file");
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError("cannot read " + file.string() + ": libpng failed to start");
    }
    PngImage img;
    std::vector<png_byte> row;
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError("cannot read " + file.string() + ": damaged PNG data");
    }
    png_init_io(png, fp.get());
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    const int colour = png_get_color_type(png, info);
    int depth = png_get_bit_depth(png, info);
    if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (colour & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
    png_color_8p sbit = nullptr;
    if (png_get_sBIT(png, info, &sbit) && sbit)
        img.significant_bits = (colour & PNG_COLOR_MASK_COLOR) ? sbit->red : sbit->gray;
    png_read_update_info(png, info);
    img.width = int(png_get_image_width(png, info));
    img.height = int(png_get_image_height(png, info));
    img.channels = (png_get_color_type(png, info) & PNG_COLOR_MASK_COLOR) ? 3 : 1;
    depth = png_get_bit_depth(png, info);
    img.bit_depth = depth;
    if (img.width < 1 || img.height < 1 || double(img.width) * img.height > double(1u << 28)) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError("cannot read " + file.string() + ": image size " + std::to_string(img.width) + "x" +
                         std::to_string(img.height) + " is not within 1 … 2^28 pixels");
    }
    row.resize(png_get_rowbytes(png, info));
    img.samples.resize(size_t(img.width) * img.height * img.channels);
    for (int y = 0; y < img.height; ++y) {
        png_read_row(png, row.data(), nullptr);
        std::uint16_t* dst = img.samples.data() + size_t(y) * img.width * img.channels;
        for (size_t i = 0; i < size_t(img.width) * img.channels; ++i)
            dst[i] = depth == 16 ? std::uint16_t((row[2 * i] << 8) | row[2 * i + 1]) : row[i];
    }
    png_destroy_read_struct(&png, &info, nullptr);
    return img;
}

namespace {
std::uint32_t be32(const std::uint8_t* p) { return (std::uint32_t(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]; }
void put16(std::vector<std::uint8_t>& v, std::uint32_t x) {
    v.push_back(std::uint8_t(x >> 8));
    v.push_back(std::uint8_t(x));
}
void put32(std::vector<std::uint8_t>& v, std::uint32_t x) {
    put16(v, x >> 16);
    put16(v, x & 0xffff);
}
// A non-negative value in the chunk's units, rounded and held to what 32 bits can say.
std::uint32_t units(double value, double unit) {
    if (!(value > 0)) return 0;
    return std::uint32_t(std::min(std::round(value / unit), 4294967295.0));
}
}  // namespace

std::vector<PngChunk> readPngChunks(const fs::path& file) {
    std::string bytes;
    {
        std::unique_ptr<FILE, int (*)(FILE*)> fp(std::fopen(file.string().c_str(), "rb"), &std::fclose);
        if (!fp) throw InputError("cannot read " + file.string() + ": cannot open the file");
        char buf[65536];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, fp.get())) > 0) bytes.append(buf, n);
    }
    static const std::uint8_t kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kSig, 8) != 0) throw InputError("cannot read " + file.string() + ": not a PNG file");
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
    std::vector<PngChunk> chunks;
    for (size_t at = 8; at < bytes.size();) {
        if (bytes.size() - at < 12) throw InputError("cannot read " + file.string() + ": truncated chunk at byte " + std::to_string(at));
        const std::uint32_t len = be32(p + at);
        if (len > bytes.size() - at - 12)
            throw InputError("cannot read " + file.string() + ": chunk at byte " + std::to_string(at) + " claims " +
                             std::to_string(len) + " bytes, more than the file holds");
        PngChunk c{std::string(bytes.data() + at + 4, 4), std::vector<std::uint8_t>(p + at + 8, p + at + 8 + len)};
        const std::uint32_t crc = std::uint32_t(crc32(crc32(0L, Z_NULL, 0), p + at + 4, len + 4));
        if (crc != be32(p + at + 8 + len))
            throw InputError("cannot read " + file.string() + ": chunk '" + c.type + "' has a wrong CRC");
        at += 12 + len;
        const bool end = c.type == "IEND";
        chunks.push_back(std::move(c));
        if (end) break;
    }
    return chunks;
}

PngChunk pngCicpChunk(int primaries, int transfer, int matrix, bool fullRange) {
    return {"cICP", {std::uint8_t(primaries), std::uint8_t(transfer), std::uint8_t(matrix), std::uint8_t(fullRange ? 1 : 0)}};
}

PngChunk pngMdcvChunk(Chromaticity red, Chromaticity green, Chromaticity blue, Chromaticity white, double maxCdM2, double minCdM2) {
    PngChunk c{"mDCv", {}};
    for (const Chromaticity& xy : {red, green, blue, white}) {
        put16(c.data, std::min<std::uint32_t>(units(xy.x, 0.00002), 0xffff));
        put16(c.data, std::min<std::uint32_t>(units(xy.y, 0.00002), 0xffff));
    }
    put32(c.data, units(maxCdM2, 0.0001));
    put32(c.data, units(minCdM2, 0.0001));
    return c;
}

PngChunk pngClliChunk(double maxCllCdM2, double maxFallCdM2) {
    PngChunk c{"cLLi", {}};
    put32(c.data, units(maxCllCdM2, 0.0001));
    put32(c.data, units(maxFallCdM2, 0.0001));
    return c;
}

}  // namespace hdrvr
