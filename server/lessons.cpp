#include "lessons.hpp"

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

LessonLibrary::LessonLibrary(std::string dir) : dir_(std::move(dir)) {}

std::vector<LessonMeta> LessonLibrary::list(std::vector<LessonError>* errors) const {
    std::vector<LessonError> local;
    std::vector<LessonMeta> all;
    try {
        all = load_lessons(dir_, errors ? errors : &local);
    } catch (const LessonError& e) {  // no lessons folder
        if (errors) errors->push_back(e);
        return {};
    }
    std::vector<LessonMeta> out;
    std::error_code ec;
    for (auto& m : all)
        if (fs::is_regular_file(fs::path(dir_) / m.id / "scene.json", ec)) out.push_back(std::move(m));
    return out;
}

std::optional<LessonFiles> LessonLibrary::get(const std::string& id) const {
    if (!valid_id(id)) return std::nullopt;
    const fs::path folder = fs::path(dir_) / id;
    auto scene = read_file(folder / "scene.json");
    auto meta = read_file(folder / "lesson.json");
    if (!scene || !meta) return std::nullopt;
    try {
        parse_lesson(*meta, id);
    } catch (const LessonError&) {
        return std::nullopt;
    }
    LessonFiles f;
    f.id = id;
    f.scene_json = std::move(*scene);
    f.lesson_md = read_file(folder / "lesson.md").value_or("");
    f.expected_json = read_file(folder / "expected.json").value_or("");
    f.lesson_json = std::move(*meta);
    return f;
}

std::string LessonLibrary::teacher_md(const std::string& id) const {
    if (!valid_id(id)) return {};
    return read_file(fs::path(dir_) / id / "teacher.md").value_or("");
}

}  // namespace hooke::server
