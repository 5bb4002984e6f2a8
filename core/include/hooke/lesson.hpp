#pragma once
/// A lesson's metadata: lessons/NN-name/lesson.json, the single home of its title, topic, course
/// order, level, goals, the generator that produces its scene.json, the analysis that produces its
/// expected.json, the observables it shows (with their theory and tolerance) and the parameters a
/// student may change. The CLI (`hooke lessons`, `hooke expected`, `hooke generate --lesson`), the
/// server (/api/lessons) and the controller (the title of a loaded lesson) all read it here.
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hooke {

/// A lesson.json that is not valid: `pointer` is the JSON pointer of the bad value ("" for the
/// document), `file` the file it came from (may be empty).
class LessonError : public std::runtime_error {
public:
    LessonError(std::string file, std::string pointer, const std::string& message);
    std::string file, pointer;
};

struct LessonObservable {
    std::string name;     ///< key in expected.json "observables"
    std::string label;    ///< shown to students
    std::string unit;     ///< "s", "rad/s", "deg", "J", "-" ...
    std::string theory;   ///< what the theory value is ("rigid physical pendulum"); empty: none
    double tolerance = -1;      ///< |measured - theory| / |theory| allowed; < 0: not given
    double tolerance_abs = -1;  ///< |measured - theory| allowed (for a theory of 0); < 0: not given
    /// "" (measured should match theory), "above" or "below" (theory is a limit the measured value
    /// must lie above or below, e.g. the stability limit a run at too large a step exceeds).
    std::string compare;
};

struct LessonParameter {
    std::string name, label, unit;
    double min = 0, max = 0, def = 0;
    std::string scale = "linear";  ///< "linear" or "log"
    bool live = false;             ///< applied as an edit without regenerating the scene
};

struct LessonMeta {
    std::string id;       ///< folder name, e.g. "01-cube-pendulum"
    std::string title;
    std::string topic;    ///< one of lesson_topics()
    double order = 0;     ///< position in a course (the picker sorts by it)
    std::string level;
    double minutes = 0;
    std::vector<std::string> goals;
    std::string preset;              ///< generator preset for `hooke generate`
    nlohmann::json generator_args;   ///< object: parameter -> number (or string)
    std::string analysis_kind;
    double analysis_duration = 0;
    long long hash_steps = 0;
    std::vector<LessonObservable> observables;
    std::vector<LessonParameter> parameters;
    nlohmann::json raw;   ///< the document as read (what /api/lessons serves)
};

/// The topics in course order: oscillations, numerical-methods, rotation, contact.
const std::vector<std::string>& lesson_topics();
/// Index of a topic in lesson_topics(), or its size for an unknown one.
std::size_t topic_rank(const std::string& topic);

/// True for folder names of the form NN-name (two digits, a dash, then lowercase letters, digits,
/// dashes or underscores; at most 64 characters): such an id never leaves the lessons folder.
bool valid_lesson_id(const std::string& id);

/// Parses and checks one lesson.json text. `id` is the folder name it must carry; `file` names it in
/// errors. Throws LessonError naming the first bad field.
LessonMeta parse_lesson(const std::string& text, const std::string& id, const std::string& file = "");

/// The generator arguments as `hooke generate` takes them: key -> value text.
std::vector<std::pair<std::string, std::string>> generator_params(const LessonMeta& m);

/// Every lesson of a folder (sub-folders with a valid id and a lesson.json), in course order: by
/// topic rank, then order, then id. An unreadable or invalid lesson.json throws its LessonError,
/// or, when `errors` is given, is left out and its error appended there.
std::vector<LessonMeta> load_lessons(const std::string& dir, std::vector<LessonError>* errors = nullptr);

/// Reads lessons/ID/lesson.json of one folder. Throws LessonError.
LessonMeta load_lesson(const std::string& lesson_dir);

/// True when `measured` is within the observable's tolerance of `theory`, or on the right side of it
/// for compare "above" / "below" (true when no tolerance or no theory applies).
bool within_tolerance(const LessonObservable& o, double measured, double theory);

}  // namespace hooke
