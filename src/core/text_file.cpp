#include "core/text_file.h"

#include "core/error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

namespace hdrvr {

std::string readTextInput(const std::filesystem::path& file, const std::string& what, std::size_t maxBytes) {
    const std::string name = what + " " + file.string();
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) throw InputError(name + ": is a folder; expected a file");
    errno = 0;
    std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(file.c_str(), "rb"), &std::fclose);
    if (!f) throw InputError(name + ": cannot be opened for reading (" + std::strerror(errno ? errno : ENOENT) + ")");
    std::string text;
    char buf[65536];
    for (;;) {
        const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
        if (n == 0) break;
        if (text.size() + n > maxBytes)
            throw InputError(name + ": larger than " + std::to_string(maxBytes >> 20) + " MiB; expected a small text file");
        text.append(buf, n);
    }
    if (std::ferror(f.get())) throw InputError(name + ": read error (" + std::strerror(errno ? errno : EIO) + ")");
    return text;
}

}  // namespace hdrvr
