// lesson.json: parse, check and list the lessons of a folder (see hooke/lesson.hpp).
#include "hooke/lesson.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hooke {

namespace fs = std::filesystem;
using nlohmann::json;

LessonError::LessonError(std::string file_, std::string pointer_, const std::string& message)
    : std::runtime_error((file_.empty() ? std::string() : file_ + ": ") + (pointer_.empty() ? "" : pointer_ + ": ") + message),
      file(std::move(file_)), pointer(std::move(pointer_)) {}

const std::vector<std::string>& lesson_topics() {
    static const std::vector<std::string> t = {"oscillations", "numerical-methods", "rotation", "contact"};
    return t;
}

std::size_t topic_rank(const std::string& topic) {
    const auto& t = lesson_topics();
    return std::size_t(std::find(t.begin(), t.end(), topic) - t.begin());
}

bool valid_lesson_id(const std::string& id) {
    if (id.size() < 4 || id.size() > 64) return false;
    if (!std::isdigit(static_cast<unsigned char>(id[0])) || !std::isdigit(static_cast<unsigned char>(id[1])) || id[2] != '-')
        return false;
    return std::all_of(id.begin() + 3, id.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    });
}

namespace {

/// Field readers that name the field in their error.
struct Reader {
    const std::string& file;
    [[noreturn]] void fail(const std::string& ptr, const std::string& msg) const { throw LessonError(file, ptr, msg); }
    const json& field(const json& obj, const std::string& ptr, const char* key, bool required = true) const {
        static const json missing;
        if (!obj.contains(key)) {
            if (required) fail(ptr + "/" + key, "missing");
            return missing;
        }
        return obj[key];
    }
    std::string str(const json& obj, const std::string& ptr, const char* key, bool required = true) const {
        const json& v = field(obj, ptr, key, required);
        if (v.is_null() && !required) return {};
        if (!v.is_string()) fail(ptr + "/" + key, "must be a string");
        if (required && v.get<std::string>().empty()) fail(ptr + "/" + key, "must not be empty");
        return v.get<std::string>();
    }
    double num(const json& obj, const std::string& ptr, const char* key, bool required = true, double def = 0) const {
        const json& v = field(obj, ptr, key, required);
        if (v.is_null() && !required) return def;
        if (!v.is_number() || !std::isfinite(v.get<double>())) fail(ptr + "/" + key, "must be a finite number");
        return v.get<double>();
    }
};

}  // namespace

LessonMeta parse_lesson(const std::string& text, const std::string& id, const std::string& file) {
    const Reader r{file};
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::parse_error& e) {
        r.fail("", std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_object()) r.fail("", "must be a JSON object");
    static const char* known[] = {"id", "title", "topic", "order", "level", "minutes", "goals", "generator",
                                  "analysis", "hash_steps", "observables", "parameters"};
    for (auto it = doc.begin(); it != doc.end(); ++it)
        if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return it.key() == k; }) == std::end(known))
            r.fail("/" + it.key(), "unknown field");
    LessonMeta m;
    m.id = r.str(doc, "", "id");
    if (!id.empty() && m.id != id) r.fail("/id", "is \"" + m.id + "\" but the folder is \"" + id + "\"");
    if (!valid_lesson_id(m.id)) r.fail("/id", "must look like NN-name (lowercase letters, digits, dashes)");
    m.title = r.str(doc, "", "title");
    m.topic = r.str(doc, "", "topic");
    if (topic_rank(m.topic) == lesson_topics().size()) {
        std::string list;
        for (const auto& t : lesson_topics()) list += (list.empty() ? "" : ", ") + t;
        r.fail("/topic", "\"" + m.topic + "\" is not one of " + list);
    }
    m.order = r.num(doc, "", "order");
    m.level = r.str(doc, "", "level");
    m.minutes = r.num(doc, "", "minutes");
    if (m.minutes <= 0) r.fail("/minutes", "must be positive");
    const json& goals = r.field(doc, "", "goals");
    if (!goals.is_array() || goals.size() < 2 || goals.size() > 4) r.fail("/goals", "must be an array of 2 to 4 strings");
    for (std::size_t i = 0; i < goals.size(); ++i) {
        if (!goals[i].is_string() || goals[i].get<std::string>().empty())
            r.fail("/goals/" + std::to_string(i), "must be a non-empty string");
        m.goals.push_back(goals[i].get<std::string>());
    }
    const json& gen = r.field(doc, "", "generator");
    if (!gen.is_object()) r.fail("/generator", "must be an object {\"preset\": ..., \"args\": {...}}");
    m.preset = r.str(gen, "/generator", "preset");
    m.generator_args = gen.contains("args") ? gen["args"] : json::object();
    if (!m.generator_args.is_object()) r.fail("/generator/args", "must be an object");
    for (auto it = m.generator_args.begin(); it != m.generator_args.end(); ++it)
        if (!(it->is_number() || it->is_string())) r.fail("/generator/args/" + it.key(), "must be a number or a string");
    const json& an = r.field(doc, "", "analysis");
    if (!an.is_object()) r.fail("/analysis", "must be an object {\"kind\": ..., \"duration\": ...}");
    m.analysis_kind = r.str(an, "/analysis", "kind");
    m.analysis_duration = r.num(an, "/analysis", "duration");
    if (m.analysis_duration <= 0) r.fail("/analysis/duration", "must be positive");
    const double hs = r.num(doc, "", "hash_steps");
    if (hs < 1 || hs != std::floor(hs) || hs > 1e9) r.fail("/hash_steps", "must be a whole number from 1 to 1e9");
    m.hash_steps = static_cast<long long>(hs);
    const json& obs = r.field(doc, "", "observables");
    if (!obs.is_array() || obs.empty()) r.fail("/observables", "must be a non-empty array");
    for (std::size_t i = 0; i < obs.size(); ++i) {
        const std::string p = "/observables/" + std::to_string(i);
        if (!obs[i].is_object()) r.fail(p, "must be an object");
        LessonObservable o;
        o.name = r.str(obs[i], p, "name");
        o.label = r.str(obs[i], p, "label");
        o.unit = r.str(obs[i], p, "unit");
        o.theory = r.str(obs[i], p, "theory", false);
        o.tolerance = r.num(obs[i], p, "tolerance", false, -1);
        o.tolerance_abs = r.num(obs[i], p, "tolerance_abs", false, -1);
        o.compare = r.str(obs[i], p, "compare", false);
        if (!o.compare.empty() && o.compare != "above" && o.compare != "below")
            r.fail(p + "/compare", "must be \"above\" or \"below\"");
        for (const auto& prev : m.observables)
            if (prev.name == o.name) r.fail(p + "/name", "\"" + o.name + "\" appears twice");
        m.observables.push_back(o);
    }
    const json& pars = r.field(doc, "", "parameters", false);
    if (!pars.is_null() && !pars.is_array()) r.fail("/parameters", "must be an array");
    if (pars.is_array())
        for (std::size_t i = 0; i < pars.size(); ++i) {
            const std::string p = "/parameters/" + std::to_string(i);
            if (!pars[i].is_object()) r.fail(p, "must be an object");
            LessonParameter q;
            q.name = r.str(pars[i], p, "name");
            q.label = r.str(pars[i], p, "label");
            q.unit = r.str(pars[i], p, "unit");
            q.min = r.num(pars[i], p, "min");
            q.max = r.num(pars[i], p, "max");
            q.def = r.num(pars[i], p, "default");
            if (!(q.min <= q.def && q.def <= q.max)) r.fail(p + "/default", "must lie between min and max");
            q.scale = pars[i].contains("scale") ? r.str(pars[i], p, "scale") : "linear";
            if (q.scale != "linear" && q.scale != "log") r.fail(p + "/scale", "must be \"linear\" or \"log\"");
            if (q.scale == "log" && q.min <= 0) r.fail(p + "/min", "must be positive for a log scale");
            if (pars[i].contains("live")) {
                if (!pars[i]["live"].is_boolean()) r.fail(p + "/live", "must be true or false");
                q.live = pars[i]["live"].get<bool>();
            }
            m.parameters.push_back(q);
        }
    m.raw = std::move(doc);
    return m;
}

std::vector<std::pair<std::string, std::string>> generator_params(const LessonMeta& m) {
    std::vector<std::pair<std::string, std::string>> out;
    for (auto it = m.generator_args.begin(); it != m.generator_args.end(); ++it)
        out.emplace_back(it.key(), it->is_string() ? it->get<std::string>() : it->dump());
    return out;
}

LessonMeta load_lesson(const std::string& lesson_dir) {
    const fs::path dir(lesson_dir);
    const fs::path file = dir / "lesson.json";
    std::ifstream in(file, std::ios::binary);
    if (!in) throw LessonError(file.string(), "", "cannot read the file");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parse_lesson(ss.str(), dir.filename().string(), file.string());
}

std::vector<LessonMeta> load_lessons(const std::string& dir, std::vector<LessonError>* errors) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw LessonError(dir, "", "no lessons folder here");
    std::vector<LessonMeta> out;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string id = e.path().filename().string();
        if (!valid_lesson_id(id) || !fs::is_regular_file(e.path() / "lesson.json", ec)) continue;
        try {
            out.push_back(load_lesson(e.path().string()));
        } catch (const LessonError& err) {
            if (!errors) throw;
            errors->push_back(err);
        }
    }
    std::sort(out.begin(), out.end(), [](const LessonMeta& a, const LessonMeta& b) {
        const auto ra = topic_rank(a.topic), rb = topic_rank(b.topic);
        if (ra != rb) return ra < rb;
        if (a.order != b.order) return a.order < b.order;
        return a.id < b.id;
    });
    return out;
}

bool within_tolerance(const LessonObservable& o, double measured, double theory) {
    if (!std::isfinite(theory)) return true;
    if (!std::isfinite(measured)) return false;
    if (o.compare == "above") return measured > theory;
    if (o.compare == "below") return measured < theory;
    const double err = std::fabs(measured - theory);
    bool ok = true, any = false;
    if (o.tolerance >= 0) {
        any = true;
        ok = ok && err <= o.tolerance * std::fabs(theory);
    }
    if (o.tolerance_abs >= 0) {
        any = true;
        ok = ok && err <= o.tolerance_abs;
    }
    return !any || ok;
}

}  // namespace hooke
