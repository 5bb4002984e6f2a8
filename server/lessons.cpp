#include "lessons.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hooke::server {

namespace fs = std::filesystem;

namespace {
std::optional<std::string> read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
}  // namespace

std::string markdown_title(const std::string& md) {
    std::istringstream in(md);
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("# ", 0) == 0) return line.substr(2);
    return {};
}

LessonLibrary::LessonLibrary(std::string dir) : dir_(std::move(dir)) {}

bool LessonLibrary::valid_id(const std::string& id) {
    if (id.size() < 4 || id.size() > 64) return false;
    if (!std::isdigit(static_cast<unsigned char>(id[0])) || !std::isdigit(static_cast<unsigned char>(id[1])) ||
        id[2] != '-')
        return false;
    return std::all_of(id.begin() + 3, id.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    });
}

std::vector<LessonInfo> LessonLibrary::list() const {
    std::vector<LessonInfo> out;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir_, ec)) {
        const std::string id = entry.path().filename().string();
        if (!valid_id(id) || !fs::is_regular_file(entry.path() / "scene.json", ec)) continue;
        std::string title = markdown_title(read_file(entry.path() / "lesson.md").value_or(""));
        out.push_back({id, title.empty() ? id : title});
    }
    std::sort(out.begin(), out.end(), [](const LessonInfo& a, const LessonInfo& b) { return a.id < b.id; });
    return out;
}

std::optional<LessonFiles> LessonLibrary::get(const std::string& id) const {
    if (!valid_id(id)) return std::nullopt;
    const fs::path folder = fs::path(dir_) / id;
    auto scene = read_file(folder / "scene.json");
    if (!scene) return std::nullopt;
    LessonFiles f;
    f.id = id;
    f.scene_json = std::move(*scene);
    f.lesson_md = read_file(folder / "lesson.md").value_or("");
    f.expected_json = read_file(folder / "expected.json").value_or("");
    return f;
}

}  // namespace hooke::server
