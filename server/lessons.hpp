#pragma once
/// The lessons folder: lessons/NN-name/{scene.json, lesson.md, expected.json}.
/// Ids are folder names; only names like "02-top" are accepted, so an id never leaves the folder.
#include <optional>
#include <string>
#include <vector>

#include "hooke/controller.hpp"

namespace hooke::server {

struct LessonInfo {
    std::string id;     ///< folder name
    std::string title;  ///< first "# " heading of lesson.md (the id when none)
};

class LessonLibrary {
public:
    explicit LessonLibrary(std::string dir);
    /// Every lesson folder holding a scene.json, sorted by id.
    std::vector<LessonInfo> list() const;
    /// The files of one lesson; nullopt for an unknown or malformed id.
    std::optional<LessonFiles> get(const std::string& id) const;
    /// True for ids of the form NN-name (digits, then lowercase letters, digits and dashes).
    static bool valid_id(const std::string& id);
    const std::string& dir() const { return dir_; }

private:
    std::string dir_;
};

/// First "# " heading of a markdown text, or empty.
std::string markdown_title(const std::string& md);

}  // namespace hooke::server
