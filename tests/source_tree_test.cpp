// Checks over the source tree itself, so that what review found once cannot come back:
// - no two files define a class, struct, union or enum of the same name in the same named namespace
//   (an ODR violation: the linker keeps one definition's inline members, so one module runs the
//   other's destructor on a type of another layout, with no diagnostic);
// - third-party headers stay in their layer: only src/dicom includes DCMTK, only src/render/vtk
//   includes VTK, only src/app includes Qt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kSourceDir = fs::path(HDRVR_SOURCE_DIR) / "src";

std::vector<fs::path> sourceFiles() {
    std::vector<fs::path> out;
    for (const auto& e : fs::recursive_directory_iterator(kSourceDir)) {
        const auto ext = e.path().extension();
        if (e.is_regular_file() && (ext == ".h" || ext == ".cpp")) out.push_back(e.path());
    }
    return out;
}

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The file with comments, string and character literals and preprocessor lines blanked out.
std::string codeOnly(const std::string& src) {
    std::string out = src;
    enum { Code, Line, Block, Str, Chr } st = Code;
    bool lineStart = true;
    for (size_t i = 0; i < out.size(); ++i) {
        const char c = src[i], n = i + 1 < src.size() ? src[i + 1] : '\0';
        switch (st) {
            case Code:
                if (lineStart && c == '#') st = Line;  // a directive: its line goes, like a comment
                else if (c == '/' && n == '/') st = Line;
                else if (c == '/' && n == '*') st = Block, out[i] = ' ';
                else if (c == '"') st = Str;
                else if (c == '\'' && !(i > 0 && std::isxdigit(static_cast<unsigned char>(src[i - 1])))) st = Chr;
                break;
            case Line:
                if (c == '\n') st = Code;
                break;
            case Block:
                if (c == '*' && n == '/') st = Code, out[i + 1] = ' ';
                break;
            case Str:
                if (c == '\\') out[i + 1] = ' ', ++i;
                else if (c == '"') st = Code;
                break;
            case Chr:
                if (c == '\\') out[i + 1] = ' ', ++i;
                else if (c == '\'') st = Code;
                break;
        }
        if (st != Code && out[i] != '\n') out[i] = ' ';
        if (c == '\n') lineStart = true;
        else if (!std::isspace(static_cast<unsigned char>(c))) lineStart = false;
    }
    return out;
}

std::vector<std::string> tokens(const std::string& code) {
    std::vector<std::string> t;
    for (size_t i = 0; i < code.size();) {
        const unsigned char c = static_cast<unsigned char>(code[i]);
        if (std::isspace(c)) {
            ++i;
        } else if (std::isalnum(c) || c == '_') {
            size_t j = i;
            while (j < code.size() && (std::isalnum(static_cast<unsigned char>(code[j])) || code[j] == '_')) ++j;
            t.push_back(code.substr(i, j - i));
            i = j;
        } else if (c == ':' && i + 1 < code.size() && code[i + 1] == ':') {
            t.emplace_back("::");
            i += 2;
        } else {
            t.emplace_back(1, code[i]);
            ++i;
        }
    }
    return t;
}

// Namespace-scope type definitions ("ns::ns::Name") in one file; types in anonymous namespaces,
// inside classes or functions have no linkage across files and are left out.
std::set<std::string> namespaceScopeTypes(const std::string& src) {
    struct Scope {
        enum Kind { Named, Anonymous, Other } kind;
        std::string name;
    };
    std::vector<Scope> stack;
    std::set<std::string> out;
    const auto t = tokens(codeOnly(src));
    const auto atNamedNamespaceScope = [&] {
        for (const auto& s : stack)
            if (s.kind != Scope::Named) return false;
        return true;
    };
    for (size_t i = 0; i < t.size(); ++i) {
        if (t[i] == "namespace") {
            std::vector<std::string> names;
            size_t j = i + 1;
            while (j < t.size() && (t[j] == "::" || t[j] == "inline" || std::isalpha(static_cast<unsigned char>(t[j][0])) || t[j][0] == '_')) {
                if (t[j] != "::" && t[j] != "inline") names.push_back(t[j]);
                ++j;
            }
            if (j < t.size() && t[j] == "{") {
                if (names.empty()) stack.push_back({Scope::Anonymous, ""});
                else {
                    std::string q;
                    for (const auto& n : names) q += (q.empty() ? "" : "::") + n;
                    stack.push_back({Scope::Named, q});
                }
                i = j;
            }
            continue;
        }
        if ((t[i] == "struct" || t[i] == "class" || t[i] == "union" || t[i] == "enum") && i + 1 < t.size()) {
            size_t j = i + 1;
            if (t[i] == "enum" && (t[j] == "class" || t[j] == "struct")) ++j;
            if (j >= t.size() || !(std::isalpha(static_cast<unsigned char>(t[j][0])) || t[j][0] == '_')) continue;
            const std::string name = t[j];
            size_t k = j + 1;
            if (k < t.size() && t[k] == "final") ++k;
            if (k < t.size() && (t[k] == "{" || t[k] == ":")) {
                while (k < t.size() && t[k] != "{" && t[k] != ";") ++k;
                if (k < t.size() && t[k] == "{") {
                    if (atNamedNamespaceScope()) {
                        std::string q;
                        for (const auto& s : stack) q += s.name + "::";
                        out.insert(q + name);
                    }
                    stack.push_back({Scope::Other, ""});
                    i = k;
                }
            }
            continue;
        }
        if (t[i] == "{") stack.push_back({Scope::Other, ""});
        else if (t[i] == "}" && !stack.empty()) stack.pop_back();
    }
    return out;
}

}  // namespace

TEST(SourceTree, ScannerFindsNamespaceScopeTypesOnly) {
    const std::string src = R"(#include <x>
namespace hdrvr {
struct A { struct Inner { int x; }; };  // "struct Fake {" in a comment
class B final : public A { void f() { struct Local {}; } };
enum class C : int { X };
struct Fwd;
template <class T> struct Tmpl { T t; };
namespace { struct Hidden {}; }
const char* s = "struct InString {";
}
namespace hdrvr::viewer { struct D {}; }
)";
    EXPECT_EQ(namespaceScopeTypes(src),
              (std::set<std::string>{"hdrvr::A", "hdrvr::B", "hdrvr::C", "hdrvr::Tmpl", "hdrvr::viewer::D"}));
}

TEST(SourceTree, NoTwoFilesDefineTheSameTypeInOneNamespace) {
    std::map<std::string, std::vector<std::string>> where;
    const auto files = sourceFiles();
    ASSERT_GT(files.size(), 50u) << "source tree not found at " << kSourceDir;
    for (const auto& f : files)
        for (const auto& type : namespaceScopeTypes(readFile(f))) where[type].push_back(fs::relative(f, kSourceDir).string());
    EXPECT_GT(where.size(), 50u);
    for (const auto& [type, list] : where) {
        std::string all;
        for (const auto& f : list) all += " " + f;
        EXPECT_EQ(list.size(), 1u) << type << " is defined in " << list.size() << " files:" << all
                                   << " (one name, one definition: rename one or share it)";
    }
}

TEST(SourceTree, ThirdPartyHeadersStayInTheirLayer) {
    struct Rule {
        const char* what;
        const char* includePrefix;
        const char* allowedUnder;
    };
    const Rule rules[] = {{"DCMTK", "dcmtk/", "dicom/"}, {"VTK", "vtk", "render/vtk/"}, {"Qt", "Q", "app/"}};
    for (const auto& f : sourceFiles()) {
        const std::string rel = fs::relative(f, kSourceDir).generic_string();
        std::istringstream lines(readFile(f));
        std::string line;
        for (int n = 1; std::getline(lines, line); ++n) {
            const auto at = line.find("#include <");
            if (at == std::string::npos) continue;
            const std::string header = line.substr(at + 10);
            for (const auto& r : rules) {
                const bool matches = header.rfind(r.includePrefix, 0) == 0 &&
                                     (std::string(r.what) != "Qt" || header.rfind("Qt", 0) == 0 ||
                                      (header.size() > 1 && std::isupper(static_cast<unsigned char>(header[1]))));
                if (matches) {
                    EXPECT_EQ(rel.rfind(r.allowedUnder, 0), 0u)
                        << rel << ":" << n << " includes " << r.what << " (" << line << "); only src/" << r.allowedUnder << " may";
                }
            }
        }
    }
}

// What differs between display kinds lives in the kind's processor (src/hdr/display/): code
// elsewhere asks the processor and never compares a kind with a named one. Naming a kind to build a
// profile of it (calibration yields an sdr or pq profile) is not a branch and is allowed.
TEST(SourceTree, OnlyDisplayProcessorsBranchOnTheDisplayKind) {
    const std::regex branch(R"((case\s+|[=!]=\s*)DisplayKind\s*::|DisplayKind\s*::\s*\w+\s*[=!]=)");
    int scanned = 0;
    for (const auto& f : sourceFiles()) {
        const std::string rel = fs::relative(f, kSourceDir).generic_string();
        if (rel.rfind("hdr/display/", 0) == 0) continue;
        ++scanned;
        std::istringstream lines(codeOnly(readFile(f)));
        std::string line;
        for (int n = 1; std::getline(lines, line); ++n)
            EXPECT_FALSE(std::regex_search(line, branch))
                << rel << ":" << n << " branches on a display kind (" << line
                << "); ask its processor instead (hdr/display/display_processor.h)";
    }
    EXPECT_GT(scanned, 50);
}

// The layers, bottom up: a folder includes its own headers and those of the layers below it, never
// one beside or above it (src/dicom and src/render are siblings over src/core and src/hdr).
TEST(SourceTree, EachLayerIncludesOnlyItselfAndTheLayersBelow) {
    const std::vector<std::pair<std::string, std::vector<std::string>>> layers = {
        {"core/", {"core/"}},
        {"hdr/perception/", {"core/", "hdr/perception/"}},
        {"hdr/plot/", {"core/", "hdr/plot/"}},
        {"hdr/display/", {"core/", "hdr/perception/", "hdr/display/"}},
        {"hdr/calibration/", {"core/", "hdr/perception/", "hdr/display/", "hdr/plot/", "hdr/calibration/"}},
        {"hdr/io/", {"core/", "hdr/"}},
        {"dicom/", {"core/", "dicom/"}},
        {"render/vtk/", {"core/", "hdr/perception/", "hdr/display/", "render/"}},
        {"render/", {"core/", "hdr/perception/", "hdr/display/", "hdr/plot/", "hdr/io/", "render/"}},
    };
    for (const auto& f : sourceFiles()) {
        const std::string rel = fs::relative(f, kSourceDir).generic_string();
        const auto layer = std::find_if(layers.begin(), layers.end(), [&](const auto& l) { return rel.rfind(l.first, 0) == 0; });
        if (layer == layers.end()) continue;  // src/app: the top, it may use everything
        std::istringstream lines(readFile(f));
        std::string line;
        for (int n = 1; std::getline(lines, line); ++n) {
            const auto at = line.find("#include \"");
            if (at == std::string::npos) continue;
            const std::string header = line.substr(at + 10, line.find('"', at + 10) - at - 10);
            // A name without a folder is a file the build generates for this target (its own).
            const bool allowed = header.find('/') == std::string::npos ||
                                 std::any_of(layer->second.begin(), layer->second.end(),
                                             [&](const std::string& p) { return header.rfind(p, 0) == 0; });
            EXPECT_TRUE(allowed) << rel << ":" << n << " includes \"" << header << "\": src/" << layer->first
                                 << " may include only its own folder and the layers below it";
        }
    }
}

// tests/ mirrors src/: tests/X/name_test.cpp tests src/X/name.{h,cpp} (or an aspect of it:
// tests/X/name_aspect_test.cpp), so the test of a file is found where the file is.
TEST(SourceTree, TestsMirrorTheSources) {
    const fs::path testDir = fs::path(HDRVR_SOURCE_DIR) / "tests";
    int checked = 0;
    for (const auto& e : fs::recursive_directory_iterator(testDir)) {
        const std::string file = e.path().filename().string();
        const std::string suffix = "_test.cpp";
        if (!e.is_regular_file() || file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
        const fs::path relDir = fs::relative(e.path().parent_path(), testDir);
        if (relDir == "." || *relDir.begin() == "fuzz") continue;  // checks of the tree itself; fuzz targets, named by input
        const std::string name = file.substr(0, file.size() - suffix.size());
        bool found = false;
        for (std::string stem = name;; stem = stem.substr(0, stem.rfind('_'))) {
            if (fs::exists(kSourceDir / relDir / (stem + ".cpp")) || fs::exists(kSourceDir / relDir / (stem + ".h"))) found = true;
            if (found || stem.find('_') == std::string::npos) break;
        }
        ++checked;
        EXPECT_TRUE(found) << "tests/" << (relDir / file).generic_string() << " has no source it mirrors: expected src/"
                           << (relDir / name).generic_string() << ".{h,cpp} (or a prefix of that name before an underscore)";
    }
    EXPECT_GT(checked, 30);
}

// Comments say why, not which tracker entry asked: "issue" and a number mean nothing to the next reader.
TEST(SourceTree, NoTrackerNumbersInCode) {
    const fs::path root(HDRVR_SOURCE_DIR);
    for (const char* dir : {"src", "tests"}) {
        for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
            if (!e.is_regular_file()) continue;
            const auto ext = e.path().extension();
            if (ext != ".h" && ext != ".cpp" && ext != ".txt" && ext != ".sh" && ext != ".glsl") continue;
            std::istringstream lines(readFile(e.path()));
            std::string line;
            for (int n = 1; std::getline(lines, line); ++n) {
                for (const char* word : {"issue ", "Issue ", "issues ", "Issues "}) {
                    const auto at = line.find(word);
                    const size_t d = at == std::string::npos ? at : at + std::string(word).size();
                    if (d != std::string::npos && d < line.size() && std::isdigit(static_cast<unsigned char>(line[d])))
                        ADD_FAILURE() << fs::relative(e.path(), root).generic_string() << ":" << n << " names a tracker entry: " << line;
                }
            }
        }
    }
}
