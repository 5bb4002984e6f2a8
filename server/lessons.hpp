#pragma once
/// The lessons folder: lessons/NN-name/{lesson.json, scene.json, lesson.md, teacher.md, expected.json}.
/// Ids are folder names; only names like "02-top" are accepted, so an id never leaves the folder.
/// Metadata (title, topic, course order, ...) comes from lesson.json through hooke/lesson.hpp.
#include <optional>
#include <string>
#include <vector>

#include "hooke/controller.hpp"
#include "hooke/lesson.hpp"

namespace hooke::server {

class LessonLibrary {
public:
    explicit LessonLibrary(std::string dir);
    /// Every lesson with a valid lesson.json and a scene.json, in course order (topic, then order).
    /// A lesson whose lesson.json is invalid is left out and its error appended to `errors`.
    std::vector<LessonMeta> list(std::vector<LessonError>* errors = nullptr) const;
    /// The files of one lesson; nullopt for an unknown or malformed id, or one without a valid
    /// lesson.json and a scene.json.
    std::optional<LessonFiles> get(const std::string& id) const;
    /// teacher.md of a lesson (empty when it has none).
    std::string teacher_md(const std::string& id) const;
    static bool valid_id(const std::string& id) { return valid_lesson_id(id); }
    const std::string& dir() const { return dir_; }

private:
    std::string dir_;
};

}  // namespace hooke::server
