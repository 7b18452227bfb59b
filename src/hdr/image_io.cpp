#include "hdr/image_io.h"

#include "hdr/error.h"
#include "hdr/output_set.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticities.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStdIO.h>
#include <png.h>

#include <cmath>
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
        throw Error("cannot encode " + file.string() + " as EXR: " + e.what());
    }
    writeFileAtomically(file, bytes);
}

namespace {

template <typename T>
void writePng(const fs::path& file, int width, int height, int channels, const std::vector<T>& data, int bitDepth) {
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
        throw Error("cannot encode " + file.string() + " as PNG: libpng failed to start");
    }
    std::vector<png_byte> row(static_cast<size_t>(width) * channels * sizeof(T));
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw Error("cannot encode " + file.string() + " as PNG: libpng error");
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
    png_write_info(png, info);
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

void writePng16(const fs::path& file, int width, int height, int channels, const std::vector<std::uint16_t>& data) {
    writePng(file, width, height, channels, data, 16);
}

}  // namespace hdrvr
