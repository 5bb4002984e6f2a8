// Display names, the CSV of the teacher's downloads and the hand-in check, in process
// (server/roster.cpp, server/handins.cpp). The hand-in's reference values are the lesson's golden
// state hash (lessons/01-cube-pendulum/expected.json) and the core stepped here.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "handins.hpp"
#include "hooke/model.hpp"
#include "hooke/simulation.hpp"
#include "roster.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using namespace hooke::server;
using nlohmann::json;

namespace {
std::optional<std::string> no_lessons(const std::string&) { return std::nullopt; }
}  // namespace

TEST_CASE("display names: letters of any script, no markup, no invisible characters, bounded") {
    std::string n = "  Ada Lovelace ";
    CHECK_FALSE(validate_display_name(n));
    CHECK(n == "Ada Lovelace");
    n = "Zo\xc3\xab O'Neil-Smith";  // Zoë O'Neil-Smith
    CHECK_FALSE(validate_display_name(n));
    n = "\xe5\xad\xa6\xe7\x94\x9f";  // 学生
    CHECK_FALSE(validate_display_name(n));
    n = "<img src=x onerror=alert(1)>";
    auto e = validate_display_name(n);
    REQUIRE(e);
    CHECK(e->find("'<'") != std::string::npos);
    CHECK(e->rfind("/name:", 0) == 0);
    n = "Ada & co";
    CHECK(validate_display_name(n));
    n = "a\"b";
    CHECK(validate_display_name(n));
    n = "Ada  Lovelace";
    e = validate_display_name(n);
    REQUIRE(e);
    CHECK(e->find("two spaces") != std::string::npos);
    n = "\xe2\x80\xae" "evil";  // U+202E right-to-left override
    e = validate_display_name(n);
    REQUIRE(e);
    CHECK(e->find("U+202E") != std::string::npos);
    n = "a\xe2\x80\x8b" "b";  // zero-width space
    CHECK(validate_display_name(n));
    n = "tab\there";
    e = validate_display_name(n);
    REQUIRE(e);
    CHECK(e->find("control") != std::string::npos);
    n = "\xc3\x28";  // invalid UTF-8
    e = validate_display_name(n);
    REQUIRE(e);
    CHECK(e->find("UTF-8 at byte 0") != std::string::npos);
    n = "\xc0\xaf";  // overlong '/'
    CHECK(validate_display_name(n));
    n = "   ";
    CHECK(validate_display_name(n));
    n = std::string(32, 'x');
    CHECK_FALSE(validate_display_name(n));
    n = std::string(33, 'x');
    e = validate_display_name(n);
    REQUIRE(e);
    CHECK(e->find("33 characters, at most 32") != std::string::npos);
    n = std::string(10 << 20, 'x');  // refused by its size before it is scanned
    CHECK(validate_display_name(n));
}

TEST_CASE("the roster keeps one entry per name and forgets the longest-disconnected first") {
    ClassRoster r;
    r.connect("Ada", 1000, 3);
    r.connect("Grace", 2000, 3);
    r.connect("Ada", 3000, 3);
    REQUIRE(r.students.size() == 2);
    CHECK(r.find("Ada")->joined_ms == 1000);
    CHECK(r.find("Ada")->last_seen_ms == 3000);
    r.disconnect("Grace", 4000);
    CHECK(r.connected_count() == 1);
    r.connect("Emmy", 5000, 3);
    r.disconnect("Emmy", 6000);
    r.connect("Sofia", 7000, 3);  // full: Grace (disconnected at 4000) goes
    CHECK(r.students.size() == 3);
    CHECK_FALSE(r.find("Grace"));
    CHECK(r.find("Emmy"));
    const json ev = roster_event("ABCDEF", "follow", r, [](const std::string& n) { return n == "Ada"; });
    CHECK(ev["type"] == "roster");
    CHECK(ev["students"][0]["name"] == "Ada");
    CHECK(ev["students"][0]["exploring"] == true);
    CHECK(ev["students"][1]["connected"] == false);
}

TEST_CASE("CSV fields: quoted, and never read as a formula") {
    CHECK(csv_text("Ada") == "Ada");
    CHECK(csv_text("=HYPERLINK(\"x\")") == "\"'=HYPERLINK(\"\"x\"\")\"");
    CHECK(csv_text("+1") == "'+1");
    CHECK(csv_text("-1") == "'-1");
    CHECK(csv_text("@SUM(A1)") == "'@SUM(A1)");
    CHECK(csv_text("period 2.56 s, k = 1e4") == "\"period 2.56 s, k = 1e4\"");
    CHECK(csv_text("two\nlines") == "\"two\nlines\"");
    CHECK(csv_number(0.1) == "0.10000000000000001");
}

TEST_CASE("a hand-in is re-run: a true value and hash are verified, a forged one is not") {
    // The independent reference: the core stepped here, and the golden hash of expected.json.
    const test::GoldenRun golden = test::golden_run("01-cube-pendulum");
    REQUIRE(golden.hash_matches);
    const std::string& scene = golden.scene;
    const json& expected = golden.expected;
    const std::uint64_t steps = golden.steps;
    const double total = golden.total;
    auto lessons = [&](const std::string& id) -> std::optional<std::string> {
        return id == "01-cube-pendulum" ? std::optional<std::string>(scene) : std::nullopt;
    };
    json msg = {{"type", "handin"}, {"answer", "E + W after 2000 steps"}, {"quantity", "total"}, {"value", total},
                {"run", {{"lesson", "01-cube-pendulum"}, {"steps", steps}, {"hash", expected["hash"]}}}};
    HandinRequest h = read_handin(msg, 2000000, lessons);
    HandinResult r = verify_handin(h, Limits{}, 4e9, 20);
    CHECK(r.verified);
    CHECK(r.computed == total);  // bit for bit: the same run
    CHECK(r.computed_hash == expected["hash"]);
    CHECK(r.steps == steps);

    msg["value"] = total * 1.02;  // forged by 2 %
    r = verify_handin(read_handin(msg, 2000000, lessons), Limits{}, 4e9, 20);
    CHECK_FALSE(r.verified);
    CHECK(r.computed == total);
    CHECK(r.reason.find("differs from the re-run") != std::string::npos);

    msg["value"] = total;
    msg["run"]["hash"] = "0123456789abcdef";  // not this run
    r = verify_handin(read_handin(msg, 2000000, lessons), Limits{}, 4e9, 20);
    CHECK_FALSE(r.verified);
    CHECK(r.reason.find("state hash 0123456789abcdef differs") != std::string::npos);

    // The period over the lesson's analysis run (6 s at dt = 5e-4), read to three digits.
    const double period = expected["observables"]["period"]["value"].get<double>();
    const double dt = json::parse(scene)["integrator"]["dt"].get<double>();
    const auto period_steps = static_cast<std::uint64_t>(std::llround(expected["analysis"]["duration"].get<double>() / dt));
    json p = {{"type", "handin"}, {"answer", "period 2.56 s at k = 1e5"}, {"quantity", "period"},
              {"value", std::round(period * 100) / 100},
              {"run", {{"scene", json::parse(scene)}, {"steps", period_steps}, {"analysis", "pendulum"}}}};
    r = verify_handin(read_handin(p, 2000000, no_lessons), Limits{}, 4e9, 20);
    CHECK(r.verified);
    CHECK(r.computed == doctest::Approx(period).epsilon(1e-9));
    p["value"] = 2.80;
    r = verify_handin(read_handin(p, 2000000, no_lessons), Limits{}, 4e9, 20);
    CHECK_FALSE(r.verified);

    // Bounded: more work than the budget is refused before any step.
    r = verify_handin(read_handin(p, 2000000, no_lessons), Limits{}, 1e5, 20);
    CHECK_FALSE(r.verified);
    CHECK(r.steps == 0);
    CHECK(r.reason.find("--max-run-work") != std::string::npos);
}

TEST_CASE("hand-in fields are checked and named") {
    auto err = [](const json& m) {
        try {
            read_handin(m, 1000, no_lessons);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const json scene = json::parse(R"({"particles":[{"id":"a","x":[0,0,0],"m":1}]})");
    json m = {{"answer", "x"}, {"quantity", "total"}, {"value", 1}, {"run", {{"scene", scene}, {"steps", 10}}}};
    CHECK(err(m).empty());
    json bad = m;
    bad["run"]["steps"] = 1001;
    CHECK(err(bad).rfind("/run/steps: 1001 steps, at most 1000", 0) == 0);
    bad = m;
    bad["quantity"] = "speed";
    CHECK(err(bad).rfind("/quantity:", 0) == 0);
    bad = m;
    bad["run"]["hash"] = "XYZ";
    CHECK(err(bad).rfind("/run/hash:", 0) == 0);
    bad = m;
    bad["run"]["lesson"] = "01-cube-pendulum";
    CHECK(err(bad).rfind("/run: give exactly one", 0) == 0);
    bad = m;
    bad["answer"] = std::string(501, 'a');
    CHECK(err(bad).rfind("/answer:", 0) == 0);
    bad = m;
    bad.erase("value");
    CHECK(err(bad).rfind("/value:", 0) == 0);
    bad = m;
    bad["run"]["extra"] = 1;
    CHECK(err(bad).rfind("/run/extra: unknown field", 0) == 0);
}

TEST_CASE("class records: the teacher's token opens them; they go after the retention") {
    ClassRecords rec(1.0, 2, 3);
    rec.open("ABCDEF", "secret");
    rec.log("ABCDEF", "join", "Ada", "");
    HandinRequest h;
    h.answer = "=cmd";
    h.quantity = "total";
    h.value = 1.5;
    h.steps = 10;
    auto id = rec.add_handin("ABCDEF", "Ada", h);
    REQUIRE(id);
    CHECK(rec.add_handin("ABCDEF", "Ada", h));
    CHECK_FALSE(rec.add_handin("ABCDEF", "Ada", h));  // --max-handins 2
    HandinResult r;
    r.verified = true;
    r.computed_ok = true;
    r.computed = 1.5;
    rec.set_result("ABCDEF", *id, r);
    std::string csv;
    CHECK(rec.handins_csv("ABCDEF", "wrong", csv) == ClassRecords::Check::forbidden);
    CHECK(csv.empty());
    CHECK(rec.handins_csv("NOPE", "secret", csv) == ClassRecords::Check::unknown);
    REQUIRE(rec.handins_csv("ABCDEF", "secret", csv) == ClassRecords::Check::ok);
    CHECK(csv.find(",Ada,'=cmd,total,1.5,1.5,yes,") != std::string::npos);
    CHECK(csv.find(",pending,") != std::string::npos);
    for (int i = 0; i < 5; ++i) rec.log("ABCDEF", "edit", "Ada", "k");
    REQUIRE(rec.activity_csv("ABCDEF", "secret", csv) == ClassRecords::Check::ok);
    CHECK(csv.find("log_full,,3 later events not logged (limit 3)") != std::string::npos);
    rec.close("ABCDEF");
    rec.purge(std::chrono::system_clock::now() + std::chrono::hours(23));
    CHECK(rec.class_count() == 1);
    rec.purge(std::chrono::system_clock::now() + std::chrono::hours(25));
    CHECK(rec.class_count() == 0);
    // A class nobody ends is kept its lifetime (12 h by default) plus the retention.
    rec.open("GHJKLM", "t");
    rec.purge(std::chrono::system_clock::now() + std::chrono::hours(35));
    CHECK(rec.class_count() == 1);
    rec.purge(std::chrono::system_clock::now() + std::chrono::hours(37));
    CHECK(rec.class_count() == 0);
}
