// A class over real sockets: the roster the teacher sees, explore mode (two students edit
// different k, the teacher's table shows both, "bring back" returns both to the teacher's
// session, one student's session shown to the class), verified hand-ins and the CSV downloads.
#include <doctest/doctest.h>

#include <httplib.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hooke/simulation.hpp"
#include "support/scenes.hpp"
#include "support/server_process.hpp"
#include "support/server_util.hpp"
#include "support/ws_client.hpp"

using namespace hooke;
using namespace hooke::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct ClassInfo {
    std::string code, token;
};

ClassInfo create_class(int http_port) {
    httplib::Client http("127.0.0.1", http_port);
    auto created = http.Post("/api/classes", json{{"teacher_key", test_teacher_key}}.dump(), "application/json");
    REQUIRE(created);
    REQUIRE(created->status == 201);
    const json cls = json::parse(created->body);
    return {cls["code"], cls["token"]};
}

/// Next event of `type` that satisfies `pred` (others skipped), or null after `timeout_s`.
json event_where(WsClient& c, const std::string& type, const std::function<bool(const json&)>& pred, double timeout_s = 10) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
        json e = c.event(type, std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count());
        if (e.is_null()) return e;
        if (pred(e)) return e;
    }
    return nullptr;
}

const json* row_of(const json& students, const std::string& name) {
    for (const auto& r : students["students"])
        if (r["name"] == name) return &r;
    return nullptr;
}

json set_all_k(std::size_t springs, double k) {
    json edits = json::array();
    for (std::size_t i = 0; i < springs; ++i) edits.push_back({{"op", "set_spring"}, {"index", i}, {"k", k}});
    return {{"type", "edit"}, {"edit", edits}};
}

/// Stiffness of a scene's first spring: its own k, else the scene's defaults.
double first_k(const json& scene) {
    const json& s0 = scene["springs"][0];
    return s0.contains("k") ? s0["k"].get<double>() : scene["defaults"]["k"].get<double>();
}

std::string post_csv(int http_port, const std::string& path, const std::string& token, int& status) {
    httplib::Client http("127.0.0.1", http_port);
    auto r = http.Post(path.c_str(), json{{"token", token}}.dump(), "application/json");
    REQUIRE(r);
    status = r->status;
    return r->body;
}

}  // namespace

TEST_CASE("roster: named students, hostile names refused, the teacher sees who is connected") {
    const fs::path tmp = scratch_dir("class_roster");
    ServerProcess srv(tmp / "data");
    const ClassInfo cls = create_class(srv.http_port);
    WsClient teacher(srv.ws_port);
    REQUIRE(host_class(teacher, cls.code, cls.token)["role"] == "teacher");
    json roster = teacher.event("roster");
    REQUIRE(roster.is_object());
    CHECK(roster["students"].empty());
    CHECK(roster["mode"] == "follow");

    WsClient ada(srv.ws_port), grace(srv.ws_port), mallory(srv.ws_port);
    for (WsClient* c : {&ada, &grace, &mallory}) c->event("hello");
    ada.send({{"type", "join"}, {"class", cls.code}, {"name", "Ada"}});
    CHECK(ada.event("class")["role"] == "viewer");
    roster = event_where(teacher, "roster", [](const json& r) { return r["students"].size() == 1; });
    REQUIRE(roster.is_object());
    CHECK(roster["students"][0]["name"] == "Ada");
    CHECK(roster["students"][0]["connected"] == true);

    // Hostile names: markup, a huge name, a name already connected. Each is refused and named.
    mallory.send({{"type", "join"}, {"class", cls.code}, {"name", "<script>alert(1)</script>"}, {"req", 1}});
    json e = mallory.event("error");
    CHECK(e["code"] == "invalid");
    CHECK(e["pointer"] == "/name");
    CHECK(e["req"] == 1);
    mallory.send({{"type", "join"}, {"class", cls.code}, {"name", std::string(500000, 'A')}});
    e = mallory.event("error");
    CHECK(e["pointer"] == "/name");
    mallory.send({{"type", "join"}, {"class", cls.code}, {"name", "Ada"}});
    e = mallory.event("error");
    CHECK(e["code"] == "name_taken");
    mallory.send({{"type", "join"}, {"class", cls.code}, {"name", 42}});
    CHECK(mallory.event("error")["pointer"] == "/name");

    grace.send({{"type", "join"}, {"class", cls.code}, {"name", " Grace "}});
    CHECK(grace.event("class")["role"] == "viewer");
    roster = event_where(teacher, "roster", [](const json& r) { return r["students"].size() == 2; });
    REQUIRE(roster.is_object());
    CHECK(roster["students"][1]["name"] == "Grace");
    // Grace's connection drops: she stays on the roster, not connected.
    grace.close();
    roster = event_where(teacher, "roster", [](const json& r) {
        return r["students"].size() == 2 && r["students"][1]["connected"] == false;
    });
    REQUIRE(roster.is_object());
    CHECK(roster["students"][0]["connected"] == true);
    // She comes back under her name (the same entry).
    WsClient grace2(srv.ws_port);
    grace2.event("hello");
    grace2.send({{"type", "join"}, {"class", cls.code}, {"name", "Grace"}});
    CHECK(grace2.event("class")["role"] == "viewer");
    roster = event_where(teacher, "roster", [](const json& r) {
        return r["students"].size() == 2 && r["students"][1]["connected"] == true;
    });
    CHECK(roster.is_object());
    // A student cannot drive the class.
    ada.send({{"type", "class_mode"}, {"mode", "explore"}});
    CHECK(ada.event("error")["code"] == "forbidden");
}

TEST_CASE("explore: two students edit different k, the teacher's table shows both, bring back returns both") {
    const fs::path tmp = scratch_dir("class_explore");
    ServerProcess srv(tmp / "data");
    const ClassInfo cls = create_class(srv.http_port);
    WsClient teacher(srv.ws_port);
    REQUIRE(host_class(teacher, cls.code, cls.token)["role"] == "teacher");
    teacher.send({{"type", "class_mode"}, {"mode", "explore"}, {"req", "x"}});
    CHECK(teacher.event("error")["code"] == "not_loaded");  // nothing to explore yet
    teacher.send({{"type", "load"}, {"scene", json::parse(cube_scene())}});
    json tl = teacher.event("loaded", scaled_s(60));
    REQUIRE(tl.is_object());
    const std::size_t springs = tl["springs"].size() ? tl["springs"].size() : 28;

    WsClient ada(srv.ws_port), grace(srv.ws_port);
    for (auto [c, name] : {std::pair{&ada, "Ada"}, std::pair{&grace, "Grace"}}) {
        c->event("hello");
        c->send({{"type", "join"}, {"class", cls.code}, {"name", name}});
        REQUIRE(c->event("loaded", scaled_s(30)).is_object());  // the teacher's scene, read-only
    }
    teacher.send({{"type", "class_mode"}, {"mode", "explore"}, {"req", "explore"}});
    json mode = event_where(teacher, "class", [](const json& e) { return e.value("req", json()) == "explore"; });
    REQUIRE(mode.is_object());
    CHECK(mode["mode"] == "explore");
    for (WsClient* c : {&ada, &grace}) {
        json st = event_where(*c, "class", [](const json& e) { return e.value("mode", "") == "explore"; });
        REQUIRE(st.is_object());
        CHECK(st["role"] == "solo");
        REQUIRE(c->event("loaded", scaled_s(60)).is_object());  // a private copy of the teacher's scene
    }
    ada.send(set_all_k(springs, 2e4));
    REQUIRE(ada.event("edited", 60).is_object());
    grace.send(set_all_k(springs, 5e4));
    REQUIRE(grace.event("edited", 60).is_object());
    // The teacher's table (1 Hz) shows both students' own k.
    json table = event_where(teacher, "students", [](const json& t) {
        const json* a = row_of(t, "Ada");
        const json* g = row_of(t, "Grace");
        return a && g && a->contains("k_max") && g->contains("k_max") && (*a)["k_max"] == 2e4 && (*g)["k_max"] == 5e4;
    }, 20);
    REQUIRE(table.is_object());
    CHECK((*row_of(table, "Ada"))["k_min"] == 2e4);
    CHECK((*row_of(table, "Grace"))["k_min"] == 5e4);
    CHECK((*row_of(table, "Ada"))["last_edit"].is_array());
    CHECK(table["students"].size() == 2);
    // The teacher's own session was not touched.
    teacher.send({{"type", "get_scene"}});
    json ts = teacher.event("scene");
    REQUIRE(ts.is_object());
    CHECK(first_k(ts["scene"]) == 1e5);

    // Show Ada's session to the class: Grace and the teacher watch it, Ada drives it.
    teacher.send({{"type", "class_show"}, {"name", "Ada"}});
    json g = event_where(grace, "class", [](const json& e) { return e.value("mode", "") == "show"; });
    REQUIRE(g.is_object());
    CHECK(g["shown"] == "Ada");
    CHECK(g["role"] == "viewer");
    ada.send({{"type", "step"}, {"n", 10}});
    auto fa = ada.frame(10), fg = grace.frame(10), ft = teacher.frame(10);
    // Frames already on their way before the step may come first: wait for the stepped one.
    for (int i = 0; i < 5 && fa && fa->diagnostics[frame_format::diagnostic_index("steps")] < 10; ++i) fa = ada.frame(10);
    for (int i = 0; i < 5 && fg && fg->diagnostics[frame_format::diagnostic_index("steps")] < 10; ++i) fg = grace.frame(10);
    for (int i = 0; i < 5 && ft && ft->diagnostics[frame_format::diagnostic_index("steps")] < 10; ++i) ft = teacher.frame(10);
    REQUIRE(fa);
    REQUIRE(fg);
    REQUIRE(ft);
    CHECK(fg->hash == fa->hash);
    CHECK(ft->hash == fa->hash);
    grace.send({{"type", "play"}});
    CHECK(grace.event("error")["code"] == "read_only");

    // Bring everyone back: both students watch the teacher's session again (k = 1e5), read-only.
    teacher.events.clear();  // from here on: what "bring back" sent
    teacher.send({{"type", "class_mode"}, {"mode", "follow"}, {"req", "back"}});
    REQUIRE(event_where(teacher, "class", [](const json& e) { return e.value("req", json()) == "back"; }).is_object());
    for (WsClient* c : {&ada, &grace}) {
        json st = event_where(*c, "class", [](const json& e) { return e.value("mode", "") == "follow"; });
        REQUIRE(st.is_object());
        CHECK(st["role"] == "viewer");
        c->send({{"type", "get_scene"}});
        json sc = c->event("scene", 30);
        REQUIRE(sc.is_object());
        CHECK(first_k(sc["scene"]) == 1e5);
        c->send(set_all_k(springs, 1e3));
        CHECK(c->event("error")["code"] == "read_only");
    }
    teacher.send({{"type", "step"}, {"n", 7}});
    auto t7 = teacher.frame(10);
    for (int i = 0; i < 5 && t7 && t7->diagnostics[frame_format::diagnostic_index("steps")] < 7; ++i) t7 = teacher.frame(10);
    REQUIRE(t7);
    for (WsClient* c : {&ada, &grace}) {
        auto f = c->frame(10);
        for (int i = 0; i < 8 && f && f->hash != t7->hash; ++i) f = c->frame(10);
        REQUIRE(f);
        CHECK(f->hash == t7->hash);
    }
    // The roster after "bring back" (sent right after the class event: it may have been read
    // already while waiting for frames).
    json roster;
    for (const auto& e : teacher.events)
        if (e["type"] == "roster" && e["mode"] == "follow") roster = e;
    if (roster.is_null()) roster = event_where(teacher, "roster", [](const json& r) { return r["mode"] == "follow"; });
    REQUIRE(roster.is_object());
    for (const auto& s : roster["students"]) CHECK(s["exploring"] == false);
}

TEST_CASE("hand-ins: a true value is verified, a forged one not, a hostile one bounded; the CSV has them") {
    const fs::path tmp = scratch_dir("class_handins");
    ServerProcess srv(tmp / "data", {"--max-run-work", "1e6"});
    const ClassInfo cls = create_class(srv.http_port);
    WsClient teacher(srv.ws_port);
    REQUIRE(host_class(teacher, cls.code, cls.token).is_object());
    teacher.send({{"type", "load"}, {"lesson", "01-cube-pendulum"}});
    REQUIRE(teacher.event("loaded", scaled_s(60)).is_object());

    // The reference: the lesson's golden hash after hash_steps, and E + W from the core here.
    const GoldenRun golden = golden_run("01-cube-pendulum");
    REQUIRE(golden.hash_matches);
    const std::string& scene = golden.scene;
    const json& expected = golden.expected;
    const std::uint64_t steps = golden.steps;
    const double total = golden.total;

    WsClient ada(srv.ws_port), grace(srv.ws_port), anon(srv.ws_port);
    for (WsClient* c : {&ada, &grace, &anon}) c->event("hello");
    ada.send({{"type", "join"}, {"class", cls.code}, {"name", "Ada"}});
    grace.send({{"type", "join"}, {"class", cls.code}, {"name", "Grace"}});
    anon.send({{"type", "join"}, {"class", cls.code}});
    for (WsClient* c : {&ada, &grace, &anon}) REQUIRE(c->event("class").is_object());

    const json run = {{"lesson", "01-cube-pendulum"}, {"steps", steps}, {"hash", expected["hash"]}};
    ada.send({{"type", "handin"}, {"answer", "E + W = " + std::to_string(total) + " J after 1 s"}, {"quantity", "total"},
              {"value", total}, {"run", run}, {"req", "a"}});
    json ack = ada.event("handin");
    REQUIRE(ack.is_object());
    CHECK(ack["status"] == "checking");
    CHECK(ack["req"] == "a");
    json done = event_where(ada, "handin", [](const json& e) { return e["status"] != "checking"; }, 60);
    REQUIRE(done.is_object());
    CHECK(done["verified"] == true);
    CHECK(done["computed"] == total);
    CHECK(done["computed_hash"] == expected["hash"]);

    grace.send({{"type", "handin"}, {"answer", "E + W = 2 J"}, {"quantity", "total"}, {"value", total + 2.0}, {"run", run}});
    done = event_where(grace, "handin", [](const json& e) { return e["status"] != "checking"; }, 60);
    REQUIRE(done.is_object());
    CHECK(done["verified"] == false);
    CHECK(done["computed"] == total);
    // The teacher saw both results.
    json tv = event_where(teacher, "handin", [](const json& e) { return e["student"] == "Grace" && e["status"] != "checking"; }, 30);
    REQUIRE(tv.is_object());
    CHECK(tv["verified"] == false);

    // Hostile hand-ins: too many steps (refused at once), too much work (refused by the worker
    // before stepping), and from an anonymous viewer. The server keeps answering.
    grace.send({{"type", "handin"}, {"answer", "x"}, {"quantity", "total"}, {"value", 1},
                {"run", {{"lesson", "01-cube-pendulum"}, {"steps", 2000000000}}}});
    json err = grace.event("error");
    CHECK(err["pointer"] == "/run/steps");
    grace.send({{"type", "handin"}, {"answer", "x"}, {"quantity", "total"}, {"value", 1},
                {"run", {{"lesson", "01-cube-pendulum"}, {"steps", 100000}}}});
    done = event_where(grace, "handin", [](const json& e) { return e["status"] != "checking"; }, 60);
    REQUIRE(done.is_object());
    CHECK(done["verified"] == false);
    CHECK(done["reason"].get<std::string>().find("--max-run-work") != std::string::npos);
    anon.send({{"type", "handin"}, {"answer", "x"}, {"quantity", "total"}, {"value", 1}, {"run", run}});
    CHECK(anon.event("error")["code"] == "invalid");
    ada.send({{"type", "ping"}, {"t", 1}});
    CHECK(ada.event("pong").is_object());

    int status = 0;
    const std::string csv = post_csv(srv.http_port, "/api/classes/" + cls.code + "/handins", cls.token, status);
    REQUIRE(status == 200);
    std::istringstream lines(csv);
    std::string header, line;
    std::getline(lines, header);
    CHECK(header.rfind("id,time_utc,student,answer,quantity,value,computed,verified,reason,", 0) == 0);
    std::vector<std::string> rows;
    while (std::getline(lines, line)) rows.push_back(line);
    REQUIRE(rows.size() == 3);
    CHECK(rows[0].find(",Ada,") != std::string::npos);
    CHECK(rows[0].find(",yes,") != std::string::npos);
    CHECK(rows[0].find(expected["hash"].get<std::string>() + "," + expected["hash"].get<std::string>()) != std::string::npos);
    CHECK(rows[1].find(",Grace,") != std::string::npos);
    CHECK(rows[1].find(",no,") != std::string::npos);
    CHECK(rows[2].find(",no,") != std::string::npos);
    // Only the teacher's token opens it; the token is never in the URL.
    post_csv(srv.http_port, "/api/classes/" + cls.code + "/handins", std::string(64, '0'), status);
    CHECK(status == 403);
    post_csv(srv.http_port, "/api/classes/ZZZZZZ/handins", cls.token, status);
    CHECK(status == 404);
    const std::string activity = post_csv(srv.http_port, "/api/classes/" + cls.code + "/activity", cls.token, status);
    REQUIRE(status == 200);
    CHECK(activity.rfind("time_utc,kind,student,detail\n", 0) == 0);
    CHECK(activity.find(",join,Ada,") != std::string::npos);
    CHECK(activity.find(",join,Grace,") != std::string::npos);
    CHECK(activity.find(",handin,Grace,E + W = 2 J") != std::string::npos);
    CHECK(activity.find(",load,,01-cube-pendulum") != std::string::npos);

    // Ending the class keeps its records for --retention-days: still downloadable.
    httplib::Client http("127.0.0.1", srv.http_port);
    auto ended = http.Post(("/api/classes/" + cls.code + "/end").c_str(), json{{"token", cls.token}}.dump(), "application/json");
    REQUIRE(ended);
    CHECK(ended->status == 200);
    post_csv(srv.http_port, "/api/classes/" + cls.code + "/handins", cls.token, status);
    CHECK(status == 200);
}
