// The lessons as a teacher uses them: every lesson folder is complete, its lesson.json loads, its
// scene.json is what its generator makes, its golden observables are within the tolerance its
// lesson.json states, lesson.md follows predict-observe-explain and names only controls the page
// has, lesson.md gives away none of teacher.md's answers, and every number teacher.md quotes from
// the theory or the measurement matches expected.json to the digits it states.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "hooke/generators.hpp"
#include "hooke/lesson.hpp"
#include "hooke/scene.hpp"
#include "support/scenes.hpp"

using namespace hooke;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kTableBegin = "<!-- observables: written by `hooke expected DIR --write` from expected.json -->";
const std::string kTableEnd = "<!-- /observables -->";

std::string lessons_dir() { return test::source_dir() + "/lessons"; }

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\r\n");
    if (a == std::string::npos) return {};
    return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

/// The texts of the page's string table for a language (web/src/i18n/LANG.ts: 'key': 'text'),
/// lower case: the labels a lesson in that language may name in bold.
std::set<std::string> table_labels(const std::string& lang) {
    std::set<std::string> out;
    const std::string text = test::read_text(test::source_dir() + "/web/src/i18n/" + lang + ".ts");
    const std::regex entry(R"re('[A-Za-z0-9_.-]+':\s*(?:'((?:[^'\\]|\\.)*)'|"((?:[^"\\]|\\.)*)"))re");
    for (std::sregex_iterator it(text.begin(), text.end(), entry), end; it != end; ++it) {
        const std::string l = trim((*it)[1].matched ? (*it)[1].str() : (*it)[2].str());
        if (!l.empty()) out.insert(lower(l));
    }
    return out;
}

/// The labels of the page's controls, plots and panels, read from the page's own source: buttons,
/// labels and headings of web/index.html and of the markup web/src builds (the inspector's fields),
/// and the plot titles. A lesson names a control by writing its label in bold.
std::set<std::string> page_labels() {
    std::set<std::string> out;
    std::vector<std::string> files = {test::source_dir() + "/web/index.html"};
    for (const auto& e : fs::directory_iterator(test::source_dir() + "/web/src"))
        if (e.path().extension() == ".ts") files.push_back(e.path().string());
    const std::regex button(R"(<button[^>]*>([^<]+)</button>)");
    const std::regex label_text(R"(<label[^>]*>([^<]+)<)");                    // <label>Rate <input ...
    const std::regex label_after(R"(<label[^>]*>\s*<input[^>]*>\s*([^<]+)</label>)");  // <label><input ...> follow</label>
    const std::regex heading(R"(<h3[^>]*>([^<]+)</h3>)");
    const std::regex field(R"(this\.field\('([^']+)')");                       // inspector number fields
    const std::regex cell(R"(<td>([^<]+)</td><td><input type="checkbox")");    // inspector check boxes
    const std::regex plot(R"(new Plot\([^{]*\{ title: '([^']+)')");
    for (const auto& f : files) {
        const std::string text = test::read_text(f);
        for (const std::regex* re : {&button, &label_text, &label_after, &heading, &field, &cell, &plot})
            for (std::sregex_iterator it(text.begin(), text.end(), *re), end; it != end; ++it) {
                const std::string l = trim((*it)[1].str());
                if (!l.empty() && l.find('$') == std::string::npos) out.insert(lower(l));
            }
    }
    for (const auto& l : table_labels("en")) out.insert(l);  // the texts of the page's string table
    return out;
}

/// The sections of a markdown text by "## " heading (text up to the next one).
std::map<std::string, std::string> sections(const std::string& md) {
    std::map<std::string, std::string> out;
    std::string name;
    std::size_t pos = 0;
    while (pos < md.size()) {
        std::size_t end = md.find('\n', pos);
        if (end == std::string::npos) end = md.size();
        const std::string line = md.substr(pos, end - pos);
        if (line.rfind("## ", 0) == 0) name = line.substr(3);
        else if (!name.empty()) out[name] += line + "\n";
        pos = end + 1;
    }
    return out;
}

/// The section whose heading starts with `prefix` ("Predict" matches "Predict (before ...)").
std::string section(const std::map<std::string, std::string>& s, const std::string& prefix) {
    for (const auto& [k, v] : s)
        if (k.rfind(prefix, 0) == 0) return v;
    return {};
}

/// Items of a markdown list ("- " or "1. " lines with their continuation lines).
std::vector<std::string> items(const std::string& text) {
    std::vector<std::string> out;
    const std::regex start(R"(^(- |\d+\. ))");
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (std::regex_search(line, start)) out.push_back(line);
        else if (!out.empty() && !trim(line).empty() && line[0] == ' ') out.back().append(1, ' ').append(trim(line));
    }
    return out;
}

std::vector<std::string> bold_terms(const std::string& text) {
    std::vector<std::string> out;
    const std::regex b(R"(\*\*([^*]+)\*\*)");
    for (std::sregex_iterator it(text.begin(), text.end(), b), end; it != end; ++it) {
        // a term may wrap across lines: markdown shows it with single spaces
        std::string t;
        for (char ch : (*it)[1].str()) {
            const bool space = ch == ' ' || ch == '\n' || ch == '\t';
            if (space && (t.empty() || t.back() == ' ')) continue;
            t += space ? ' ' : ch;
        }
        out.push_back(trim(t));
    }
    return out;
}

/// Half a unit in the last digit of a number as written ("2.5552" -> 5e-5, "9.46e+03" -> 5).
double half_ulp(const std::string& num) {
    std::string mant = num;
    int exp10 = 0;
    const auto e = num.find_first_of("eE");
    if (e != std::string::npos) {
        mant = num.substr(0, e);
        exp10 = std::stoi(num.substr(e + 1));
    }
    const auto dot = mant.find('.');
    const int decimals = dot == std::string::npos ? 0 : int(mant.size() - dot - 1);
    return 0.5 * std::pow(10.0, exp10 - decimals);
}

int significant_digits(const std::string& num) {
    std::string mant = num.substr(0, num.find_first_of("eE"));
    std::string digits;
    for (char c : mant)
        if (std::isdigit(static_cast<unsigned char>(c))) digits += c;
    const auto first = digits.find_first_not_of('0');
    if (first == std::string::npos) return 0;
    // a whole number's trailing zeros are not significant: "20" degrees is one digit
    std::size_t last = digits.size();
    if (mant.find('.') == std::string::npos)
        while (last > first + 1 && digits[last - 1] == '0') --last;
    return int(last - first);
}

/// True when `value` rounds to the number as written.
bool matches_stated(const std::string& stated, double value) {
    return std::fabs(std::stod(stated) - value) <= half_ulp(stated) * (1 + 1e-9) + 1e-300;
}

struct Quantity {
    std::string number;  // as written
    std::string unit;    // normalized
};

std::string normal_unit(const std::string& u) {
    if (u == "degrees" || u == "degree" || u == "°") return "deg";
    if (u == "m/s²") return "m/s^2";
    if (u == "kg m²/s") return "kg m^2/s";
    if (u == "kg m²") return "kg m^2";
    return u;
}

/// Numbers followed by a unit in a text ("2.56 s", "0.6 rad/s", "30 degrees").
std::vector<Quantity> quantities(const std::string& text) {
    static const std::vector<std::string> units = {"m/s^2", "m/s²", "m/s", "1/s", "rad/s", "kg m^2/s", "kg m²/s", "kg m²", "kg m^2", "kg/s", "N/m", "N m",
                                                   "degrees", "degree", "deg", "°", "kg", "J", "m", "s", "N", "Hz"};
    std::vector<Quantity> out;
    const std::regex num(R"((^|[^\w.])(\d+(?:\.\d+)?(?:[eE][-+]?\d+)?))");
    for (std::sregex_iterator it(text.begin(), text.end(), num), end; it != end; ++it) {
        const std::size_t after = std::size_t(it->position(2) + it->length(2));
        std::size_t p = after;
        while (p < text.size() && text[p] == ' ') ++p;
        for (const auto& u : units) {
            if (text.compare(p, u.size(), u) != 0) continue;
            const std::size_t q = p + u.size();
            if (q < text.size() && (std::isalnum(static_cast<unsigned char>(text[q])) || text[q] == '/' || text[q] == '^')) continue;
            out.push_back({(*it)[2].str(), normal_unit(u)});
            break;
        }
    }
    return out;
}

struct TableRow {
    std::string key, theory, measured, unit;
};

/// The rows of teacher.md's generated observables table.
std::vector<TableRow> teacher_table(const std::string& md) {
    std::vector<TableRow> rows;
    const auto a = md.find(kTableBegin), b = md.find(kTableEnd);
    if (a == std::string::npos || b == std::string::npos || b < a) return rows;
    const std::string block = md.substr(a, b - a);
    const std::regex row(R"(\|(?:\\\||[^|\n])*\(`([a-z0-9_]+)`\)\s*\|\s*([^|\n]+?)\s*\|\s*([^|\n]+?)\s*\|\s*([^|\n]+?)\s*\|)");
    for (std::sregex_iterator it(block.begin(), block.end(), row), end; it != end; ++it)
        rows.push_back({(*it)[1].str(), (*it)[2].str(), (*it)[3].str(), (*it)[4].str()});
    return rows;
}

struct Lesson {
    fs::path dir;
    LessonMeta meta;
    json expected;
    std::string md, teacher;
};

std::vector<Lesson> all_lessons() {
    std::vector<Lesson> out;
    for (const LessonMeta& m : load_lessons(lessons_dir())) {
        Lesson l{fs::path(lessons_dir()) / m.id, m, json(), "", ""};
        l.expected = json::parse(test::read_text((l.dir / "expected.json").string()));
        l.md = test::read_text((l.dir / "lesson.md").string());
        l.teacher = test::read_text((l.dir / "teacher.md").string());
        out.push_back(std::move(l));
    }
    return out;
}

/// Every number a teacher.md quotes in bold with its observable, **2.555 s** (`period`), is that
/// observable's measured or theory value (expected.json's `obs`) to the digits it states.
void check_quoted_numbers(const std::string& teacher, const json& obs) {
    const std::regex quoted(R"(\*\*(-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)[^*]*\*\*\s*\(`([a-z0-9_]+)`)");
    for (std::sregex_iterator it(teacher.begin(), teacher.end(), quoted), end; it != end; ++it) {
        const std::string num = (*it)[1].str(), key = (*it)[2].str();
        CAPTURE(num);
        CAPTURE(key);
        REQUIRE(obs.contains(key));
        const json& o = obs[key];
        const bool value_ok = matches_stated(num, o.at("value").get<double>());
        const bool theory_ok = o.contains("theory") && matches_stated(num, o["theory"].get<double>());
        CHECK((value_ok || theory_ok));
    }
}

/// The answers of a teacher.md: the numbers in bold, and the theory and measured values of its table.
std::vector<Quantity> teacher_answers(const std::string& teacher) {
    std::vector<Quantity> answers;
    for (const auto& term : bold_terms(teacher))
        for (const auto& q : quantities(term)) answers.push_back(q);
    for (const auto& r : teacher_table(teacher))
        for (const std::string* cellp : {&r.theory, &r.measured})
            if (*cellp != "-") answers.push_back({*cellp, normal_unit(r.unit)});
    return answers;
}

/// No number of the student's text gives away one of `answers` (same unit, and the same number to
/// the digits the text states: "2.6 s" gives away 2.555 s; "1 m", one significant digit, only an exact 1 m).
void check_gives_away_none(const std::string& student_text, const std::vector<Quantity>& answers) {
    for (const auto& q : quantities(student_text)) {
        for (const auto& a : answers) {
            if (a.unit != q.unit) continue;
            const double av = std::stod(a.number), qv = std::stod(q.number);
            const bool same = significant_digits(q.number) >= 2 ? matches_stated(q.number, av)
                                                                 : std::fabs(av - qv) <= 1e-12 * std::fabs(qv);
            CAPTURE(q.number + " " + q.unit);
            CAPTURE(a.number + " " + a.unit);
            CHECK_FALSE(same);
        }
    }
}

}  // namespace

TEST_CASE("every lesson folder has lesson.md, teacher.md, lesson.json, scene.json and expected.json") {
    std::size_t folders = 0;
    for (const auto& e : fs::directory_iterator(lessons_dir())) {
        if (!e.is_directory()) continue;
        ++folders;
        const std::string id = e.path().filename().string();
        CAPTURE(id);
        CHECK(valid_lesson_id(id));
        for (const char* f : {"lesson.md", "teacher.md", "lesson.json", "scene.json", "expected.json"}) {
            CAPTURE(f);
            CHECK(fs::is_regular_file(e.path() / f));
        }
    }
    // every folder loads (load_lessons throws on a bad lesson.json), none is left out
    CHECK(load_lessons(lessons_dir()).size() == folders);
    CHECK(folders >= 8);
}

TEST_CASE("lessons come in course order: topic by topic, then by order; the page knows the same topics") {
    const auto all = load_lessons(lessons_dir());
    for (std::size_t i = 1; i < all.size(); ++i) {
        CAPTURE(all[i].id);
        const auto a = topic_rank(all[i - 1].topic), b = topic_rank(all[i].topic);
        CHECK((a < b || (a == b && all[i - 1].order <= all[i].order)));
    }
    // web/src/lessons.ts groups the picker with its own copy of the topic order: it must be this one
    const std::string ts = test::read_text(test::source_dir() + "/web/src/lessons.ts");
    const std::regex topic(R"(\['([a-z-]+)', '[^']+'\])");
    std::vector<std::string> page;
    for (std::sregex_iterator it(ts.begin(), ts.end(), topic), end; it != end; ++it) page.push_back((*it)[1].str());
    CHECK(page == lesson_topics());
}

TEST_CASE("scene.json of every lesson is exactly what its lesson.json generator makes") {
    for (const LessonMeta& m : load_lessons(lessons_dir())) {
        CAPTURE(m.id);
        SceneSpec spec = generate(m.preset, generator_params(m));
        spec.name = m.title;
        CHECK(scene_to_json_text(spec) + "\n" == test::read_text(lessons_dir() + "/" + m.id + "/scene.json"));
    }
}

TEST_CASE("golden observables are within the tolerance lesson.json states (the rows of `hooke lessons`)") {
    int checked = 0;
    for (const Lesson& l : all_lessons()) {
        CAPTURE(l.meta.id);
        CHECK(l.expected.at("analysis").at("kind") == l.meta.analysis_kind);
        CHECK(l.expected.at("hash_steps").get<long long>() == l.meta.hash_steps);
        // a parameter's default is the scene's value: the generator's argument of that name
        for (const LessonParameter& p : l.meta.parameters)
            if (l.meta.generator_args.contains(p.name)) {
                CAPTURE(p.name);
                CHECK(p.def == l.meta.generator_args[p.name].get<double>());
            }
        const json& obs = l.expected.at("observables");
        for (const LessonObservable& o : l.meta.observables) {
            CAPTURE(o.name);
            REQUIRE(obs.contains(o.name));
            CHECK(obs[o.name].at("unit").get<std::string>() == o.unit);
            const bool has_theory = obs[o.name].contains("theory");
            // a theory value shown to a class comes with a tolerance (or a side of a limit)
            CHECK(has_theory == (o.tolerance >= 0 || o.tolerance_abs >= 0 || !o.compare.empty()));
            if (!has_theory) continue;
            const double v = obs[o.name]["value"].get<double>(), t = obs[o.name]["theory"].get<double>();
            CHECK(within_tolerance(o, v, t));
            ++checked;
        }
    }
    CHECK(checked >= 20);
}

TEST_CASE("lesson.md: title, level, time and goals of lesson.json; predict, observe, explain, what to try") {
    for (const Lesson& l : all_lessons()) {
        CAPTURE(l.meta.id);
        CHECK(l.md.rfind("# " + l.meta.title + "\n", 0) == 0);
        std::ostringstream minutes;
        minutes << l.meta.minutes;
        CHECK(l.md.find("**Level:** " + l.meta.level + " · **Time:** " + minutes.str() + " min") != std::string::npos);
        for (const auto& g : l.meta.goals) {
            CAPTURE(g);
            CHECK(l.md.find("\n- " + g + "\n") != std::string::npos);
        }
        const auto s = sections(l.md);
        std::size_t last = 0;
        for (const char* name : {"Predict", "Observe", "Explain", "What to try"}) {
            CAPTURE(name);
            const auto at = l.md.find("\n## " + std::string(name));
            REQUIRE(at != std::string::npos);
            CHECK(at > last);  // in this order
            last = at;
            CHECK(items(section(s, name)).size() >= 2);
        }
        for (const char* asks : {"Predict", "Explain"}) {
            CAPTURE(asks);
            for (const auto& it : items(section(s, asks))) {
                CAPTURE(it);
                CHECK(it.find('?') != std::string::npos);  // each item asks something
            }
        }
        // no developer notes in the student's text
        for (const char* dev : {"PHYSICS.md", "docs/", "`hooke", "--", "Smallest model"}) {
            CAPTURE(dev);
            CHECK(l.md.find(dev) == std::string::npos);
        }
    }
}

TEST_CASE("every control a lesson names (in bold) exists in the page, and every 'What to try' item names one") {
    const auto labels = page_labels();
    // the extraction itself finds the page's controls (a broken regex must not pass everything)
    for (const char* must : {"play", "reset", "dt", "integrator", "unstretch springs", "mass [kg]", "k [n/m]", "pinned",
                             "tilt of the axis", "second integrator", "teacher mode"}) {
        CAPTURE(must);
        CHECK(labels.count(must) == 1);
    }
    for (const Lesson& l : all_lessons()) {
        CAPTURE(l.meta.id);
        const auto s = sections(l.md);
        for (const char* name : {"Observe", "What to try"})
            for (const auto& term : bold_terms(section(s, name))) {
                CAPTURE(term);
                CHECK(labels.count(lower(term)) == 1);
            }
        for (const auto& it : items(section(s, "What to try"))) {
            CAPTURE(it);
            CHECK(!bold_terms(it).empty());
        }
    }
}

TEST_CASE("teacher.md: answers to predict and explain, its observables table matches expected.json to the digits stated") {
    for (const Lesson& l : all_lessons()) {
        CAPTURE(l.meta.id);
        CHECK(l.teacher.rfind("# " + l.meta.title + ": teacher's notes\n", 0) == 0);
        for (const char* part : {"## Answers", "**Predict**", "**Explain**", "## Theory and measurement",
                                 "## Common misconceptions", "## Running it with a class"}) {
            CAPTURE(part);
            CHECK(l.teacher.find(part) != std::string::npos);
        }
        const json& obs = l.expected.at("observables");
        const auto rows = teacher_table(l.teacher);
        std::set<std::string> keys;
        for (const auto& r : rows) {
            CAPTURE(r.key);
            keys.insert(r.key);
            REQUIRE(obs.contains(r.key));
            const json& o = obs[r.key];
            CHECK(r.unit == o.at("unit").get<std::string>());
            if (o.contains("theory")) {
                CAPTURE(r.theory);
                CHECK(matches_stated(r.theory, o["theory"].get<double>()));
            } else {
                CHECK(r.theory == "-");
            }
            CAPTURE(r.measured);
            CHECK(matches_stated(r.measured, o.at("value").get<double>()));
        }
        for (const LessonObservable& o : l.meta.observables) {
            CAPTURE(o.name);
            CHECK(keys.count(o.name) == 1);  // the table shows every observable of the lesson
        }
        // the run the theory section describes is the lesson's: its "dt = ... s" is the generator's
        const std::string theory = section(sections(l.teacher), "Theory and measurement");
        const std::regex dt_re(R"(dt = (\d+(?:\.\d+)?(?:e-?\d+)?) s)");
        for (std::sregex_iterator it(theory.begin(), theory.end(), dt_re), end; it != end; ++it) {
            CAPTURE((*it)[0].str());
            REQUIRE(l.meta.generator_args.contains("dt"));
            CHECK(std::stod((*it)[1].str()) == l.meta.generator_args["dt"].get<double>());
        }
        // numbers quoted in the text with their observable, **2.555 s** (`period`), match it too
        check_quoted_numbers(l.teacher, obs);
    }
}

TEST_CASE("no student text shows an answer from teacher.md") {
    for (const Lesson& l : all_lessons()) {
        CAPTURE(l.meta.id);
        const std::vector<Quantity> answers = teacher_answers(l.teacher);
        CHECK(!answers.empty());
        check_gives_away_none(l.md, answers);
    }
}

TEST_CASE("a number teacher.md quotes close to a golden observable is that observable, to the digits it states") {
    // A teacher's note that copies a golden value must follow it when the golden is regenerated:
    // any number with a unit within 5e-5 (relative) of some lesson's measured or theory value of
    // that unit must round to it. (Lessons quote each other: the pendulum quotes the cube.)
    struct Golden {
        std::string where;
        double value;
        std::string unit;
    };
    std::vector<Golden> goldens;
    const auto all = all_lessons();
    for (const Lesson& l : all)
        for (auto it = l.expected.at("observables").begin(); it != l.expected.at("observables").end(); ++it)
            for (const char* f : {"value", "theory"})
                if (it->contains(f) && (*it)[f].is_number())
                    goldens.push_back({l.meta.id + " " + it.key() + " " + f, (*it)[f].get<double>(), normal_unit((*it)["unit"].get<std::string>())});
    REQUIRE(goldens.size() > 50);
    int near = 0;
    for (const Lesson& l : all) {
        CAPTURE(l.meta.id);
        for (const auto& q : quantities(l.teacher)) {
            const double v = std::stod(q.number);
            bool close = false, exact = false;
            std::string which;
            for (const auto& g : goldens) {
                if (g.unit != q.unit || g.value == 0 || std::fabs(v - g.value) > 5e-5 * std::fabs(g.value)) continue;
                close = true;
                which += g.where + " = " + std::to_string(g.value) + "; ";
                exact = exact || matches_stated(q.number, g.value);
            }
            if (!close) continue;
            ++near;
            CAPTURE(q.number + " " + q.unit);
            CAPTURE(which);
            CHECK(exact);
        }
    }
    CHECK(near >= 20);  // the notes do quote their goldens: the check is not vacuous
}

TEST_CASE("the checks above catch what they are for") {
    CHECK(matches_stated("2.555220", 2.555219503533464));
    CHECK_FALSE(matches_stated("2.555252", 2.555219503533464));
    CHECK(matches_stated("9.46e+03", 9464.1));
    CHECK_FALSE(matches_stated("9.47e+03", 9464.1));
    const auto q = quantities("a 2.6 s swing, 30 degrees, k = 1e5 N/m and 2 ms (no unit: 3), a = 2.36 m/s², 1 m/s");
    REQUIRE(q.size() == 5);
    CHECK(q[3].number == "2.36");
    CHECK(q[3].unit == "m/s^2");
    CHECK(q[4].unit == "m/s");
    CHECK(q[0].number == "2.6");
    CHECK(q[0].unit == "s");
    CHECK(q[1].unit == "deg");
    CHECK(q[2].unit == "N/m");
    const auto rows = teacher_table(kTableBegin + "\n| quantity | theory | measured | unit |\n|---|---|---|---|\n"
                                    "| pendulum period (`period`) | 2.555220 | 2.555252 | s |\n" + kTableEnd);
    REQUIRE(rows.size() == 1);
    CHECK(rows[0].key == "period");
    CHECK(rows[0].measured == "2.555252");
}

TEST_CASE("lesson.json errors name the file, the field and what is wrong") {
    const std::string good = test::read_text(lessons_dir() + "/01-cube-pendulum/lesson.json");
    CHECK(parse_lesson(good, "01-cube-pendulum").title == "Cube pendulum");
    const auto error_of = [&](const std::function<void(json&)>& change, const std::string& id = "01-cube-pendulum") {
        json j = json::parse(good);
        change(j);
        try {
            parse_lesson(j.dump(), id, "lessons/x/lesson.json");
        } catch (const LessonError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    CHECK(error_of([](json& j) { j.erase("title"); }) == "lessons/x/lesson.json: /title: missing");
    CHECK(error_of([](json& j) { j["topic"] = "optics"; }).find("/topic: \"optics\" is not one of oscillations") != std::string::npos);
    CHECK(error_of([](json&) {}, "02-top").find("/id: is \"01-cube-pendulum\" but the folder is \"02-top\"") != std::string::npos);
    CHECK(error_of([](json& j) { j["goals"] = json::array({"one"}); }).find("/goals: must be an array of 2 to 4") != std::string::npos);
    CHECK(error_of([](json& j) { j["observables"][0]["compare"] = "near"; }).find("/observables/0/compare") != std::string::npos);
    CHECK(error_of([](json& j) { j["parameters"][0]["default"] = 1e9; }).find("/parameters/0/default: must lie between") != std::string::npos);
    CHECK(error_of([](json& j) { j["colour"] = "red"; }).find("/colour: unknown field") != std::string::npos);
    CHECK(error_of([](json& j) { j["hash_steps"] = 2.5; }).find("/hash_steps") != std::string::npos);
    try {
        parse_lesson("{\"id\": ", "01-cube-pendulum", "f.json");
        FAIL("no error");
    } catch (const LessonError& e) {
        CHECK(std::string(e.what()).rfind("f.json: not valid JSON", 0) == 0);
    }
}

// ---- translations: lesson.xx.md, teacher.xx.md and lesson.xx.json (the page shows them in language xx)

namespace {

/// The words of the lesson format in a language: lesson.xx.md and teacher.xx.md follow lesson.md's
/// and teacher.md's format with these in place of the English ones.
struct LessonWords {
    std::string level, time, teacher_title, predict, observe, explain, try_it, answers, theory, misconceptions, running;
};
const std::map<std::string, LessonWords>& lesson_words() {
    static const std::map<std::string, LessonWords> w = {
        {"es", {"**Nivel:** ", " · **Duración:** ", ": notas docentes", "Predice", "Observa", "Explica", "Qué probar",
                "## Respuestas", "## Teoría y medida", "## Errores frecuentes", "## Cómo llevarla a clase"}},
    };
    return w;
}

/// A text with decimal commas ("0,125 kg") written with decimal points, for the number checks.
std::string decimal_points(const std::string& s) { return std::regex_replace(s, std::regex(R"((\d),(\d))"), "$1.$2"); }

struct Translation {
    std::string lang;
    json meta;  // lesson.xx.json
    std::string md, teacher;
};

/// The translations of a lesson folder: each language with a lesson.xx.json, lesson.xx.md or teacher.xx.md.
std::vector<Translation> translations(const Lesson& l) {
    std::set<std::string> langs;
    const std::regex name(R"((lesson|teacher)\.([a-z]{2})\.(md|json))");
    for (const auto& e : fs::directory_iterator(l.dir)) {
        std::smatch m;
        const std::string f = e.path().filename().string();
        if (std::regex_match(f, m, name)) langs.insert(m[2].str());
    }
    std::vector<Translation> out;
    for (const auto& lang : langs) {
        Translation t{lang, json(), "", ""};
        for (const char* f : {"lesson.", "teacher."})
            for (const char* ext : {".md", ".json"}) {
                if (std::string(f) == "teacher." && std::string(ext) == ".json") continue;
                const fs::path p = l.dir / (f + lang + ext);
                CAPTURE(p.string());
                REQUIRE(fs::is_regular_file(p));  // all three files, or none
            }
        t.meta = json::parse(test::read_text((l.dir / ("lesson." + lang + ".json")).string()));
        t.md = test::read_text((l.dir / ("lesson." + lang + ".md")).string());
        t.teacher = test::read_text((l.dir / ("teacher." + lang + ".md")).string());
        out.push_back(std::move(t));
    }
    return out;
}

}  // namespace

TEST_CASE("the four core lessons are in Spanish; every translation has lesson.xx.md, teacher.xx.md and lesson.xx.json") {
    std::set<std::string> spanish;
    for (const Lesson& l : all_lessons()) {
        CAPTURE(l.meta.id);
        for (const Translation& t : translations(l)) {
            CAPTURE(t.lang);
            CHECK(lesson_words().count(t.lang) == 1);  // a language the format check knows
            if (t.lang == "es") spanish.insert(l.meta.id);
        }
    }
    CHECK(spanish == std::set<std::string>{"01-cube-pendulum", "02-top", "04-unbalanced-top", "05-irregular-object"});
}

TEST_CASE("lesson.xx.json: lesson.json's title, level, goals and the labels of its observables and parameters") {
    for (const Lesson& l : all_lessons())
        for (const Translation& t : translations(l)) {
            CAPTURE(l.meta.id);
            CAPTURE(t.lang);
            const json& j = t.meta;
            REQUIRE(j.is_object());
            std::set<std::string> keys;
            for (const auto& [k, v] : j.items()) keys.insert(k);
            CHECK(keys == std::set<std::string>{"title", "level", "goals", "observables", "parameters"});
            CHECK(!j.value("title", std::string()).empty());
            CHECK(j.value("title", std::string()) != l.meta.title);  // translated
            CHECK(!j.value("level", std::string()).empty());
            REQUIRE(j["goals"].is_array());
            CHECK(j["goals"].size() == l.meta.goals.size());
            std::set<std::string> obs, par, obs_t, par_t;
            for (const auto& o : l.meta.observables) obs.insert(o.name);
            for (const auto& p : l.meta.parameters) par.insert(p.name);
            for (const auto& [k, v] : j["observables"].items()) { CHECK(!v.get<std::string>().empty()); obs_t.insert(k); }
            for (const auto& [k, v] : j["parameters"].items()) { CHECK(!v.get<std::string>().empty()); par_t.insert(k); }
            CHECK(obs_t == obs);
            CHECK(par_t == par);
        }
}

TEST_CASE("lesson.xx.md follows lesson.md's format in its language and names the page's controls in that language") {
    for (const Lesson& l : all_lessons())
        for (const Translation& t : translations(l)) {
            CAPTURE(l.meta.id);
            CAPTURE(t.lang);
            const LessonWords& w = lesson_words().at(t.lang);
            const auto labels = table_labels(t.lang);
            CHECK(t.md.rfind("# " + t.meta["title"].get<std::string>() + "\n", 0) == 0);
            std::ostringstream minutes;
            minutes << l.meta.minutes;
            CHECK(t.md.find(w.level + t.meta["level"].get<std::string>() + w.time + minutes.str() + " min") != std::string::npos);
            for (const auto& g : t.meta["goals"]) {
                CAPTURE(g.get<std::string>());
                CHECK(t.md.find("\n- " + g.get<std::string>() + "\n") != std::string::npos);
            }
            const auto s = sections(t.md), en = sections(l.md);
            std::size_t last = 0;
            const std::vector<std::pair<std::string, const char*>> parts = {
                {w.predict, "Predict"}, {w.observe, "Observe"}, {w.explain, "Explain"}, {w.try_it, "What to try"}};
            for (const auto& part : parts) {
                const std::string& name = part.first;  // named: CAPTURE's lambda captures it
                const char* english = part.second;
                CAPTURE(name);
                const auto at = t.md.find("\n## " + name);
                REQUIRE(at != std::string::npos);
                CHECK(at > last);
                last = at;
                // as many questions and suggestions as the English text
                CHECK(items(section(s, name)).size() == items(section(en, english)).size());
            }
            for (const std::string& asks : {w.predict, w.explain})
                for (const auto& it : items(section(s, asks))) {
                    CAPTURE(it);
                    CHECK(it.find('?') != std::string::npos);
                }
            for (const std::string& name : {w.observe, w.try_it})
                for (const auto& term : bold_terms(section(s, name))) {
                    CAPTURE(term);
                    CHECK(labels.count(lower(term)) == 1);  // a control of the page, in this language
                }
            for (const auto& it : items(section(s, w.try_it))) {
                CAPTURE(it);
                CHECK(!bold_terms(it).empty());
            }
            for (const char* dev : {"PHYSICS.md", "docs/", "`hooke", "--", "Smallest model"}) {
                CAPTURE(dev);
                CHECK(t.md.find(dev) == std::string::npos);
            }
        }
}

TEST_CASE("teacher.xx.md: answers in its language, its observables table and quoted numbers match expected.json") {
    for (const Lesson& l : all_lessons())
        for (const Translation& t : translations(l)) {
            CAPTURE(l.meta.id);
            CAPTURE(t.lang);
            const LessonWords& w = lesson_words().at(t.lang);
            CHECK(t.teacher.rfind("# " + t.meta["title"].get<std::string>() + w.teacher_title + "\n", 0) == 0);
            for (const std::string& part : {w.answers, "**" + w.predict + "**", "**" + w.explain + "**", w.theory,
                                            w.misconceptions, w.running}) {
                CAPTURE(part);
                CHECK(t.teacher.find(part) != std::string::npos);
            }
            const std::string teacher = decimal_points(t.teacher);
            const json& obs = l.expected.at("observables");
            std::set<std::string> keys;
            for (const auto& r : teacher_table(teacher)) {
                CAPTURE(r.key);
                keys.insert(r.key);
                REQUIRE(obs.contains(r.key));
                const json& o = obs[r.key];
                CHECK(normal_unit(r.unit) == normal_unit(o.at("unit").get<std::string>()));  // "°" for "deg"
                if (o.contains("theory")) {
                    CAPTURE(r.theory);
                    CHECK(matches_stated(r.theory, o["theory"].get<double>()));
                } else {
                    CHECK(r.theory == "-");
                }
                CAPTURE(r.measured);
                CHECK(matches_stated(r.measured, o.at("value").get<double>()));
            }
            for (const LessonObservable& o : l.meta.observables) {
                CAPTURE(o.name);
                CHECK(keys.count(o.name) == 1);
            }
            const std::string theory = section(sections(teacher), w.theory.substr(3));
            const std::regex dt_re(R"(dt = (\d+(?:\.\d+)?(?:e-?\d+)?) s)");
            std::size_t dts = 0;
            for (std::sregex_iterator it(theory.begin(), theory.end(), dt_re), end; it != end; ++it, ++dts) {
                CAPTURE((*it)[0].str());
                CHECK(std::stod((*it)[1].str()) == l.meta.generator_args["dt"].get<double>());
            }
            CHECK(dts >= 1);
            check_quoted_numbers(teacher, obs);
            // the student's text in this language gives away none of these answers
            check_gives_away_none(decimal_points(t.md), teacher_answers(teacher));
        }
}

TEST_CASE("the translation checks catch what they are for") {
    CHECK(decimal_points("0,125 kg, (0,5, 0,5) and 1, 2") == "0.125 kg, (0.5, 0.5) and 1, 2");
    const auto es = table_labels("es"), en = table_labels("en");
    // the string tables are read: controls the Spanish lessons name, and the English ones
    for (const char* must : {"iniciar", "reiniciar", "masa [kg]", "fija", "segundo integrador", "destensar muelles"}) {
        CAPTURE(must);
        CHECK(es.count(must) == 1);
    }
    CHECK(en.count("play") == 1);
    CHECK(en.count("iniciar") == 0);
    const auto q = quantities(decimal_points("cae 0,92 m en 0,434 s"));
    REQUIRE(q.size() == 2);
    CHECK(q[1].number == "0.434");
}
