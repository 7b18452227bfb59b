#pragma once
// Display profiles as JSON files (resources/displays/*.json, /etc/hdrvr/displays, user folders).
#include "hdr/display/display_profile.h"

#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr {

// Parses and validates a profile. `origin` names the source in error messages (a file path).
// Throws InputError naming the field and the value; unknown fields are refused with the valid ones.
DisplayProfile parseDisplayProfile(const std::string& jsonText, const std::string& origin);
DisplayProfile loadDisplayProfile(const std::filesystem::path& file);

// The inverse of parseDisplayProfile: parse(toJson(p)) == p, field for field.
std::string displayProfileToJson(const DisplayProfile& profile);

// Finds profiles by name in an ordered list of folders; the first folder that has NAME.json wins, so
// user folders listed first override site folders, which override the built-in ones.
class ProfileLibrary {
public:
    explicit ProfileLibrary(std::vector<std::filesystem::path> folders);
    // NAME or a path to a .json file. Throws InputError listing the known names when NAME is unknown.
    DisplayProfile load(const std::string& nameOrFile) const;
    std::vector<std::string> names() const;  // sorted, unique
    const std::vector<std::filesystem::path>& folders() const { return folders_; }

private:
    std::vector<std::filesystem::path> folders_;
};

}  // namespace hdrvr
