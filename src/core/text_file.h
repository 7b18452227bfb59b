#pragma once
// Reading a small text input (a display profile, a preset, a measurement file) the one way: with a
// size bound, so that /dev/zero or a mistyped image path fails at once instead of reading without
// limit, and with errors that name the real cause (a folder, a link loop, no permission).
#include <cstddef>
#include <filesystem>
#include <string>

namespace hdrvr {

// 16 MiB: far above any profile (the largest, with a measured panel table, is ~200 KiB).
constexpr std::size_t kMaxTextInputBytes = std::size_t(16) << 20;

// The whole of `file`. Throws InputError "WHAT FILE: …" when it is a folder, cannot be opened (with
// the system's reason: missing, link loop, permission) or holds more than `maxBytes`.
std::string readTextInput(const std::filesystem::path& file, const std::string& what,
                          std::size_t maxBytes = kMaxTextInputBytes);

}  // namespace hdrvr
