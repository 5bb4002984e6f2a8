// Reconnect and persistence over real sockets: a private session resumed with its token (same
// state hash), wrong, used and expired tokens, the bounds on parked sessions; a teacher and a
// student reconnecting into a class; a class that survives kill -9 and a restart at its last
// saved state, with its roster, hand-ins and activity log; forged rows, an oversized state and a
// corrupt classes.db; persisted classes expire; hand-ins are bounded and kept --retention-days.
#include <doctest/doctest.h>

#include <httplib.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>
#include <algorithm>
#include <sstream>
#include <thread>

#include "hooke/simulation.hpp"
#include "support/server_process.hpp"
#include "support/server_util.hpp"
#include "support/ws_client.hpp"

using namespace hooke;
using namespace hooke::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// The token of the "resumable" event this client has received (its events so far, then the socket).
std::string resume_token(WsClient& c) {
    for (auto it = c.events.rbegin(); it != c.events.rend(); ++it)
        if ((*it)["type"] == "resumable") return (*it)["token"];
    json e = c.event("resumable");
    return e.is_object() ? e["token"].get<std::string>() : std::string();
}

/// Connect, load `scene`, step `n` and return the frame after the steps.
FrameView load_and_step(WsClient& c, const std::string& scene, int n) {
    REQUIRE(c.event("hello").is_object());
    c.send({{"type", "load"}, {"scene", json::parse(scene)}});
    REQUIRE(c.event("loaded").is_object());
    c.send({{"type", "step"}, {"n", n}});
    std::optional<FrameView> f;
    for (int i = 0; i < 20 && (!f || f->diagnostics[22] < n); ++i) f = c.frame();
    REQUIRE(f);
    REQUIRE(f->diagnostics[22] == n);
    return *f;
}

json create_class(int http_port) {
    httplib::Client http("127.0.0.1", http_port);
    auto r = http.Post("/api/classes", json{{"teacher_key", test_teacher_key}}.dump(), "application/json");
    REQUIRE(r);
    REQUIRE(r->status == 201);
    return json::parse(r->body);
}

/// A frame of the session this client is in, once its catch-up (loaded ... frame) arrived.
FrameView next_frame(WsClient& c) {
    auto f = c.frame(10.0);
    REQUIRE(f);
    return *f;
}

void sql(const fs::path& db, const std::string& statement) {
    sqlite3* h = nullptr;
    REQUIRE(sqlite3_open(db.c_str(), &h) == SQLITE_OK);
    char* err = nullptr;
    const int rc = sqlite3_exec(h, statement.c_str(), nullptr, nullptr, &err);
    const std::string msg = err ? err : "";
    sqlite3_free(err);
    sqlite3_close(h);
    REQUIRE_MESSAGE(rc == SQLITE_OK, msg);
}

long long sql_count(const fs::path& db, const std::string& where = "1") {
    sqlite3* h = nullptr;
    REQUIRE(sqlite3_open(db.c_str(), &h) == SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    long long n = -1;
    if (sqlite3_prepare_v2(h, ("SELECT COUNT(*) FROM classes WHERE " + where).c_str(), -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
        n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(h);
    return n;
}

/// The first event of `type` this client has received already, else the next one.
json seen_or_next(WsClient& c, const std::string& type) {
    for (const auto& e : c.events)
        if (e.value("type", "") == type) return e;
    return c.event(type);
}

/// One number from the database (-1 when the query fails).
long long sql_number(const fs::path& db, const std::string& query) {
    sqlite3* h = nullptr;
    REQUIRE(sqlite3_open(db.c_str(), &h) == SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    long long n = -1;
    if (sqlite3_prepare_v2(h, query.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
        n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(h);
    return n;
}

std::string lesson_file(const std::string& lesson, const std::string& file) {
    const char* src = std::getenv("HOOKE_SOURCE_DIR");
    REQUIRE(src);
    return read_file(fs::path(src) / "lessons" / lesson / file);
}

/// Next event of `type` that satisfies `pred` (others skipped), or null after `timeout_s`.
json event_where(WsClient& c, const std::string& type, const std::function<bool(const json&)>& pred, double timeout_s = 10) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
        json e = c.event(type, std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count());
        if (e.is_null() || pred(e)) return e;
    }
    return nullptr;
}

/// CSV rows (header left out) of a class's hand-ins or activity, with the HTTP status.
std::vector<std::string> csv_rows(int http_port, const std::string& code, const std::string& what, const std::string& token,
                                  int& status) {
    httplib::Client http("127.0.0.1", http_port);
    auto r = http.Post(("/api/classes/" + code + "/" + what).c_str(), json{{"token", token}}.dump(), "application/json");
    REQUIRE(r);
    status = r->status;
    std::vector<std::string> rows;
    std::istringstream lines(r->body);
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) rows.push_back(line);
    return rows;
}

/// Hand in E + W of the cube pendulum lesson after `steps`, claiming `value`; the final answer.
json hand_in(WsClient& c, std::uint64_t steps, const std::string& hash, double value, const std::string& answer) {
    c.send({{"type", "handin"}, {"answer", answer}, {"quantity", "total"}, {"value", value},
            {"run", {{"lesson", "01-cube-pendulum"}, {"steps", steps}, {"hash", hash}}}});
    return event_where(c, "handin", [](const json& e) { return e["status"] != "checking"; }, 60);
}

bool wait_for(const std::function<bool()>& ok, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (ok()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return ok();
}

}  // namespace

TEST_CASE("a closed private session resumes with its token, bit-identical; wrong and used tokens do not") {
    const fs::path tmp = scratch_dir("resume_solo");
    ServerProcess srv(tmp / "data");
    std::string token;
    FrameView before;
    {
        WsClient a(srv.ws_port);
        before = load_and_step(a, cube_scene(), 1500);
        token = resume_token(a);
        REQUIRE(token.size() == 64);
        a.close();
    }
    Simulation ref = Simulation::from_json_text(cube_scene());
    ref.step(1500);
    REQUIRE(before.hash == ref.hash());

    WsClient b(srv.ws_port);
    b.event("hello");
    b.send({{"type", "resume"}, {"token", std::string(64, 'a')}, {"req", "r1"}});
    json bad = b.event("error");
    CHECK(bad["code"] == "not_found");
    CHECK(bad["pointer"] == "/token");
    CHECK(bad["req"] == "r1");
    b.send({{"type", "resume"}, {"token", 5}});
    CHECK(b.event("error")["pointer"] == "/token");

    b.send({{"type", "resume"}, {"token", token}, {"req", "r2"}});
    json ok = b.event("resumed");
    REQUIRE(ok.is_object());
    CHECK(ok["req"] == "r2");
    const std::string rotated = resume_token(b);
    CHECK(rotated.size() == 64);
    CHECK(rotated != token);
    json loaded = b.event("loaded");
    REQUIRE(loaded.is_object());
    CHECK(loaded["ids"].size() == 8);
    FrameView after = next_frame(b);
    CHECK(after.hash == before.hash);  // the same Controller: not a copy, the state itself
    CHECK(after.t == before.t);
    // It goes on exactly as the core does.
    b.send({{"type", "step"}, {"n", 500}});
    std::optional<FrameView> f;
    for (int i = 0; i < 20 && (!f || f->diagnostics[22] < 2000); ++i) f = b.frame();
    REQUIRE(f);
    ref.step(500);
    CHECK(f->hash == ref.hash());

    // A token works once: the first one is spent, and another connection cannot take it.
    WsClient c(srv.ws_port);
    c.event("hello");
    c.send({{"type", "resume"}, {"token", token}});
    CHECK(c.event("error")["code"] == "not_found");
    // The rotated token taken by a second connection while the first still holds the session:
    // the new one gets it, the old one is closed.
    c.send({{"type", "resume"}, {"token", rotated}});
    REQUIRE(c.event("resumed").is_object());
    CHECK(!b.event("loaded", 2.0).is_object());  // b was closed
    CHECK(next_frame(c).diagnostics[22] == 2000);
    // The token is never in the server's log.
    CHECK(read_file(srv.log_path).find(rotated) == std::string::npos);
    CHECK(read_file(srv.log_path).find(token) == std::string::npos);
}

TEST_CASE("parked sessions are bounded in count and expire after --resume-minutes") {
    const fs::path tmp = scratch_dir("resume_bounds");
    // a 6 s grace period (longer under the sanitizers, so the set-up below stays inside it)
    const double grace_s = scaled_s(6.0);
    ServerProcess srv(tmp / "data", {"--resume-minutes", std::to_string(grace_s / 60), "--resume-max-sessions", "2"});
    std::vector<std::string> tokens;
    std::vector<std::chrono::steady_clock::time_point> closed;
    for (int i = 0; i < 3; ++i) {
        WsClient a(srv.ws_port);
        load_and_step(a, cube_scene(), 10);
        tokens.push_back(resume_token(a));
        a.close();
        closed.push_back(std::chrono::steady_clock::now());
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    // Three closed, two kept: the oldest went first, although its grace period had not ended.
    WsClient b(srv.ws_port);
    b.event("hello");
    b.send({{"type", "resume"}, {"token", tokens[0]}});
    CHECK(b.event("error")["code"] == "not_found");
    REQUIRE(std::chrono::steady_clock::now() - closed[0] < std::chrono::duration<double>(grace_s - 1));  // not by expiry
    b.send({{"type", "resume"}, {"token", tokens[1]}});
    CHECK(b.event("resumed").is_object());
    // After the grace period the third is gone.
    std::this_thread::sleep_until(closed[2] + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>(grace_s + 1.5)));
    WsClient c(srv.ws_port);
    c.event("hello");
    c.send({{"type", "resume"}, {"token", tokens[2]}});
    json e = c.event("error");
    CHECK(e["code"] == "not_found");
    CHECK(e["message"].get<std::string>().find("a token works once") != std::string::npos);
}

TEST_CASE("a teacher reconnects and still drives the class; a reconnected student sees the teacher's frame") {
    const fs::path tmp = scratch_dir("resume_class");
    ServerProcess srv(tmp / "data");
    const json cls = create_class(srv.http_port);
    const std::string code = cls["code"], token = cls["token"];
    auto teacher = std::make_unique<WsClient>(srv.ws_port);
    teacher->event("hello");
    teacher->send({{"type", "host"}, {"class", code}, {"token", token}});
    REQUIRE(teacher->event("class")["role"] == "teacher");
    teacher->send({{"type", "load"}, {"scene", json::parse(cube_scene())}});
    REQUIRE(teacher->event("loaded").is_object());
    auto student = std::make_unique<WsClient>(srv.ws_port);
    student->event("hello");
    student->send({{"type", "join"}, {"class", code}});
    REQUIRE(student->event("class")["role"] == "viewer");

    teacher->close();
    teacher = std::make_unique<WsClient>(srv.ws_port);
    teacher->event("hello");
    teacher->send({{"type", "host"}, {"class", code}, {"token", token}});
    REQUIRE(teacher->event("class")["role"] == "teacher");
    teacher->send({{"type", "edit"}, {"edit", {{"op", "set_spring"}, {"index", 0}, {"k", 2.5e4}}}});
    REQUIRE(teacher->event("edited").is_object());
    json e = student->event("edited");
    REQUIRE(e.is_object());
    CHECK(e["edits"][0]["k"] == 2.5e4);
    teacher->send({{"type", "step"}, {"n", 700}});
    std::optional<FrameView> tf;
    for (int i = 0; i < 20 && (!tf || tf->diagnostics[22] < 700); ++i) tf = teacher->frame();
    REQUIRE(tf);

    student->close();
    student = std::make_unique<WsClient>(srv.ws_port);
    student->event("hello");
    student->send({{"type", "join"}, {"class", code}});
    REQUIRE(student->event("class")["role"] == "viewer");
    FrameView sf = next_frame(*student);
    CHECK(sf.hash == tf->hash);
    CHECK(sf.t == tf->t);
    CHECK(read_file(srv.log_path).find(token) == std::string::npos);
}

TEST_CASE("kill -9 during a class: after a restart the class is back at its last saved state; saved scenes are intact") {
    const fs::path tmp = scratch_dir("resume_kill");
    const fs::path data = tmp / "data";
    std::string code, token, scene_id;
    FrameView saved_frame;
    json edited_k;
    // The hand-ins' reference: the lesson's golden hash after hash_steps, and E + W from the core.
    const json expected = json::parse(lesson_file("01-cube-pendulum", "expected.json"));
    const auto handin_steps = expected["hash_steps"].get<std::uint64_t>();
    const std::string handin_hash = expected["hash"];
    Simulation reference = Simulation::from_json_text(lesson_file("01-cube-pendulum", "scene.json"));
    reference.step(handin_steps);
    REQUIRE(hash_hex(reference.hash()) == handin_hash);
    const double handin_total = reference.diagnostics().total;
    {
        ServerProcess srv(data, {"--class-save-seconds", "0.5"});
        httplib::Client http("127.0.0.1", srv.http_port);
        auto saved = http.Post("/api/scenes", cube_scene(), "application/json");
        REQUIRE(saved);
        REQUIRE(saved->status == 201);
        scene_id = json::parse(saved->body)["id"];
        const json cls = create_class(srv.http_port);
        code = cls["code"];
        token = cls["token"];
        WsClient teacher(srv.ws_port);
        REQUIRE(host_class(teacher, code, token)["role"] == "teacher");
        teacher.send({{"type", "load"}, {"lesson", "01-cube-pendulum"}});
        REQUIRE(teacher.event("loaded", scaled_s(60.0)).is_object());
        teacher.send({{"type", "edit"}, {"edit", {{"op", "set_spring"}, {"index", 3}, {"k", 12345.5}}}});
        REQUIRE(teacher.event("edited").is_object());
        teacher.send({{"type", "step"}, {"n", 900}});
        std::optional<FrameView> f;
        for (int i = 0; i < 20 && (!f || f->diagnostics[22] < 900); ++i) f = teacher.frame();
        REQUIRE(f);
        saved_frame = *f;
        WsClient student(srv.ws_port);
        student.event("hello");
        student.send({{"type", "join"}, {"class", code}});
        REQUIRE(student.event("class")["role"] == "viewer");
        // Two named students hand in E + W of the lesson's run: Ada the true value, Grace a forged one.
        WsClient ada(srv.ws_port), grace(srv.ws_port);
        for (auto [c, name] : {std::pair<WsClient*, const char*>{&ada, "Ada"}, {&grace, "Grace H."}}) {
            c->event("hello");
            c->send({{"type", "join"}, {"class", code}, {"name", name}});
            REQUIRE(c->event("class")["role"] == "viewer");
        }
        json done = hand_in(ada, handin_steps, handin_hash, handin_total, "E + W after 2000 steps");
        REQUIRE(done.is_object());
        REQUIRE(done["verified"] == true);
        done = hand_in(grace, handin_steps, handin_hash, handin_total + 1.0, "E + W = 1 J more");
        REQUIRE(done.is_object());
        REQUIRE(done["verified"] == false);
        grace.close();  // Grace left before the crash, Ada is still there
        REQUIRE(event_where(teacher, "roster", [](const json& r) {
                    return r["students"].size() == 2 && r["students"][1]["connected"] == false;
                }).is_object());
        // Saved within a second or so (the hub looks each second; the store writes at once).
        REQUIRE(wait_for([&] { return sql_count(data / "classes.db", "state LIKE '%12345.5%' AND state LIKE '%\"t\":" +
                                                                     json(saved_frame.t).dump() + "%'") == 1; },
                         10.0));
        REQUIRE(wait_for([&] { return sql_count(data / "classes.db", "roster LIKE '%\"Ada\"%' AND roster LIKE '%\"Grace H.\"%'") == 1; },
                         10.0));
        REQUIRE(wait_for([&] {
            return sql_number(data / "classes.db", "SELECT COUNT(*) FROM handins WHERE record LIKE '%\"checked\":true%'") == 2;
        }, 10.0));
        srv.kill_now();
    }
    // The database holds the token's hash, never the token.
    CHECK(read_file(data / "classes.db").find(token) == std::string::npos);
    CHECK(read_file(data / "classes.db-wal").find(token) == std::string::npos);

    const auto t0 = std::chrono::steady_clock::now();
    ServerProcess srv(data);
    WsClient teacher(srv.ws_port);
    json role = host_class(teacher, code, token);
    REQUIRE(role.is_object());
    CHECK(role["role"] == "teacher");
    json loaded = teacher.event("loaded");
    REQUIRE(loaded.is_object());
    CHECK(loaded["source"]["lesson"] == "01-cube-pendulum");
    CHECK(loaded["k"][3] == 12345.5);
    FrameView tf = next_frame(teacher);
    CHECK(tf.hash == saved_frame.hash);  // the state round-trips bit for bit
    CHECK(tf.t == saved_frame.t);
    // The roster is back, every student not connected, in order of first join.
    json roster = seen_or_next(teacher, "roster");
    REQUIRE(roster.is_object());
    REQUIRE(roster["students"].size() == 2);
    CHECK(roster["students"][0]["name"] == "Ada");
    CHECK(roster["students"][1]["name"] == "Grace H.");
    for (const auto& st : roster["students"]) {
        CHECK(st["connected"] == false);
        CHECK(st["joined_ms"].get<long long>() > 0);
        CHECK(st["last_seen_ms"].get<long long>() >= st["joined_ms"].get<long long>());
    }
    WsClient student(srv.ws_port);
    student.event("hello");
    student.send({{"type", "join"}, {"class", code}});
    REQUIRE(student.event("class")["role"] == "viewer");
    CHECK(next_frame(student).hash == saved_frame.hash);
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
    // Ada reconnects with her name: the same roster entry, connected again.
    WsClient ada(srv.ws_port);
    ada.event("hello");
    ada.send({{"type", "join"}, {"class", code}, {"name", "Ada"}});
    REQUIRE(ada.event("class")["role"] == "viewer");
    json back = event_where(teacher, "roster", [](const json& r) { return r["students"].size() == 2 && r["students"][0]["connected"] == true; });
    REQUIRE(back.is_object());
    CHECK(back["students"][0]["name"] == "Ada");
    CHECK(back["students"][0]["joined_ms"] == roster["students"][0]["joined_ms"]);
    CHECK(back["students"][1]["connected"] == false);
    // The hand-ins made before kill -9 are in the CSV, verified and not; the activity log too.
    int status = 0;
    const std::vector<std::string> handins = csv_rows(srv.http_port, code, "handins", token, status);
    REQUIRE(status == 200);
    REQUIRE(handins.size() == 2);
    CHECK(handins[0].rfind("1,", 0) == 0);
    CHECK(handins[0].find(",Ada,E + W after 2000 steps,total,") != std::string::npos);
    CHECK(handins[0].find(",yes,") != std::string::npos);
    CHECK(handins[0].find(handin_hash + "," + handin_hash) != std::string::npos);
    CHECK(handins[1].rfind("2,", 0) == 0);
    CHECK(handins[1].find(",Grace H.,E + W = 1 J more,total,") != std::string::npos);
    CHECK(handins[1].find(",no,") != std::string::npos);
    const std::vector<std::string> activity = csv_rows(srv.http_port, code, "activity", token, status);
    REQUIRE(status == 200);
    auto logged = [&](const std::string& what) {
        return std::any_of(activity.begin(), activity.end(), [&](const std::string& l) { return l.find(what) != std::string::npos; });
    };
    CHECK(logged(",join,Ada,"));
    CHECK(logged(",handin,Grace H.,E + W = 1 J more"));
    CHECK(logged(",disconnect,Grace H.,"));
    CHECK(logged(",rejoin,Ada,"));  // after the restart, on the same log
    CHECK(csv_rows(srv.http_port, code, "handins", std::string(64, '0'), status).empty());
    CHECK(status == 403);
    // A wrong token is still refused; the teacher still drives.
    WsClient intruder(srv.ws_port);
    intruder.event("hello");
    intruder.send({{"type", "host"}, {"class", code}, {"token", std::string(64, '0')}});
    CHECK(intruder.event("error")["code"] == "forbidden");
    teacher.send({{"type", "play"}});
    std::optional<FrameView> moving;
    for (int i = 0; i < 10; ++i) moving = student.frame();
    REQUIRE(moving);
    CHECK(moving->t > saved_frame.t);
    // The saved scene is intact.
    httplib::Client http("127.0.0.1", srv.http_port);
    auto got = http.Get(("/api/scenes/" + scene_id).c_str());
    REQUIRE(got);
    CHECK(got->status == 200);
    CHECK(got->body == cube_scene());
    CHECK(read_file(srv.log_path).find("class " + code + " restored") != std::string::npos);
}

TEST_CASE("forged class rows, an oversized state and a corrupt classes.db: clear errors, the server starts") {
    const fs::path tmp = scratch_dir("resume_hostile");
    const fs::path data = tmp / "data";
    std::string code, token;
    {
        ServerProcess srv(data);
        const json cls = create_class(srv.http_port);
        code = cls["code"];
        token = cls["token"];
        REQUIRE(srv.stop() == 0);
    }
    const std::string hash64(64, 'a');
    // Rows no server wrote: a bad code, a token that is not a hash, times that are text, a state
    // that is not JSON, one whose particles do not match its state, one nested too deep, a huge one.
    sql(data / "classes.db",
        "INSERT INTO classes (code, token_hash, created_ms, last_active_ms, state, roster) VALUES "
        "('bad code!', '" + hash64 + "', strftime('%s','now')*1000, strftime('%s','now')*1000, NULL, '[]'),"
        "('QQQQQ2', 'secret-token', strftime('%s','now')*1000, strftime('%s','now')*1000, NULL, '[]'),"
        "('QQQQQ3', '" + hash64 + "', 'yesterday', strftime('%s','now')*1000, NULL, '[]'),"
        "('QQQQQ4', '" + hash64 + "', strftime('%s','now')*1000, strftime('%s','now')*1000, '{oops', 'not json'),"
        "('QQQQQ5', '" + hash64 + "', strftime('%s','now')*1000, strftime('%s','now')*1000, "
        "'{\"format\":\"hooke-session\",\"version\":1,\"energy_reference\":0,\"scene\":" +
            [] { std::string s = cube_scene(); std::string out; for (char c : s) { if (c == '\'') out += "''"; else out += c; } return out; }() +
        ",\"state\":{\"t\":0,\"dissipated\":0,\"x\":[1,2,3],\"v\":[1,2,3]}}', '[]'),"
        "('QQQQQ6', '" + hash64 + "', strftime('%s','now')*1000, strftime('%s','now')*1000, '" + std::string(100, '[') + "', '[]'),"
        "('QQQQQ7', '" + hash64 + "', strftime('%s','now')*1000, strftime('%s','now')*1000, "
        "'\"' || hex(zeroblob(600000)) || '\"', '[]'),"
        "('QQQQQ8', '" + hash64 + "', 0, 0, NULL, '[]')");
    {
        ServerProcess srv(data, {"--max-class-state-bytes", "1000000"});
        const std::string log = read_file(srv.log_path);
        CHECK(log.find("(code \"bad code!\") rejected and deleted: the code is not 6 characters") != std::string::npos);
        CHECK(log.find("(code \"QQQQQ2\") rejected and deleted: token_hash is not 64 hex digits") != std::string::npos);
        CHECK(log.find("(code \"QQQQQ3\") rejected and deleted: created_ms and last_active_ms must be integers") != std::string::npos);
        CHECK(log.find("class QQQQQ4 restored: saved state rejected") != std::string::npos);
        CHECK(log.find("(code \"QQQQQ4\"): roster is not a JSON array") != std::string::npos);
        CHECK(log.find("class QQQQQ5 restored: saved state rejected: /state/x: must have 24 numbers") != std::string::npos);
        CHECK(log.find("class QQQQQ6 restored: saved state rejected") != std::string::npos);
        CHECK(log.find("(code \"QQQQQ7\"): saved state of 1200002 bytes exceeds --max-class-state-bytes") != std::string::npos);
        CHECK(log.find("class QQQQQ8 ended while the server was down") != std::string::npos);
        CHECK(log.find("class " + code + " restored") != std::string::npos);
        // The real class works, and its teacher drives it.
        WsClient teacher(srv.ws_port);
        CHECK(host_class(teacher, code, token)["role"] == "teacher");
        // A forged class starts empty; nobody knows a token for it.
        WsClient s(srv.ws_port);
        s.event("hello");
        s.send({{"type", "join"}, {"class", "QQQQQ5"}});
        CHECK(s.event("class")["role"] == "viewer");
        json st = s.event("status");
        CHECK(st["status"] == "empty");
        REQUIRE(srv.stop() == 0);
    }
    CHECK(sql_count(data / "classes.db") == 5);  // the real one, 4, 5, 6, 7; the rejected and expired ones deleted

    // A classes.db that is not a database: moved aside, the server starts, saved scenes are untouched.
    std::string scene_id;
    {
        ServerProcess srv(data);
        httplib::Client http("127.0.0.1", srv.http_port);
        auto saved = http.Post("/api/scenes", cube_scene(), "application/json");
        REQUIRE(saved);
        scene_id = json::parse(saved->body)["id"];
        REQUIRE(srv.stop() == 0);
    }
    fs::remove(data / "classes.db-wal");
    write_file(data / "classes.db", std::string(8192, 'x'));
    ServerProcess srv(data);
    const std::string log = read_file(srv.log_path);
    CHECK(log.find("classes.db could not be read") != std::string::npos);
    CHECK(log.find("classes start empty") != std::string::npos);
    bool kept = false;
    for (const auto& f : fs::directory_iterator(data))
        kept = kept || (f.path().filename().string().rfind("classes.db.corrupt-", 0) == 0 && fs::file_size(f.path()) == 8192);
    CHECK(kept);
    httplib::Client http("127.0.0.1", srv.http_port);
    auto got = http.Get(("/api/scenes/" + scene_id).c_str());
    REQUIRE(got);
    CHECK(got->body == cube_scene());
    const json cls = create_class(srv.http_port);  // classes work again, in a new classes.db
    CHECK(cls["code"].is_string());
}

TEST_CASE("persisted classes expire after --class-idle-minutes and leave the database") {
    const fs::path tmp = scratch_dir("resume_expiry");
    const fs::path data = tmp / "data";
    ServerProcess srv(data, {"--class-idle-minutes", "0.03"});  // 1.8 s
    const json cls = create_class(srv.http_port);
    const std::string code = cls["code"];
    REQUIRE(sql_count(data / "classes.db", "code = '" + code + "'") == 1);
    {
        WsClient teacher(srv.ws_port);
        REQUIRE(host_class(teacher, code, cls["token"].get<std::string>())["role"] == "teacher");
        // Connected: not idle, however long it takes.
        std::this_thread::sleep_for(std::chrono::milliseconds(2500));
        CHECK(sql_count(data / "classes.db", "code = '" + code + "'") == 1);
        teacher.close();
    }
    CHECK(wait_for([&] { return sql_count(data / "classes.db", "code = '" + code + "'") == 0; }, 10.0));
    WsClient late(srv.ws_port);
    late.event("hello");
    late.send({{"type", "join"}, {"class", code}});
    CHECK(late.event("error")["code"] == "not_found");
}

TEST_CASE("hand-ins in classes.db: bounded per class, forged rows refused, deleted --retention-days after the class ends") {
    const fs::path tmp = scratch_dir("resume_handins");
    const fs::path data = tmp / "data";
    const std::vector<std::string> args = {"--max-handins", "2", "--retention-days", "0"};
    const json expected = json::parse(lesson_file("01-cube-pendulum", "expected.json"));
    const auto steps = expected["hash_steps"].get<std::uint64_t>();
    std::string code, token;
    {
        ServerProcess srv(data, args);
        const json cls = create_class(srv.http_port);
        code = cls["code"];
        token = cls["token"];
        WsClient ada(srv.ws_port);
        ada.event("hello");
        ada.send({{"type", "join"}, {"class", code}, {"name", "Ada"}});
        REQUIRE(ada.event("class").is_object());
        for (int i = 0; i < 2; ++i) REQUIRE(hand_in(ada, steps, expected["hash"], 1.0, "try " + std::to_string(i)).is_object());
        // The third is over --max-handins: refused at once, nothing stored.
        ada.send({{"type", "handin"}, {"answer", "try 2"}, {"quantity", "total"}, {"value", 1},
                  {"run", {{"lesson", "01-cube-pendulum"}, {"steps", steps}}}});
        CHECK(ada.event("error")["code"] == "limit");
        REQUIRE(wait_for([&] { return sql_number(data / "classes.db", "SELECT COUNT(*) FROM handins WHERE record LIKE '%\"checked\":true%'") == 2; }, 10.0));
        REQUIRE(srv.stop() == 0);
    }
    CHECK(sql_number(data / "classes.db", "SELECT COUNT(*) FROM handins") == 2);
    // Rows no server wrote: a hand-in that is not JSON, one beyond --max-handins, a log line over
    // the size the server writes, records of a forged class.
    sql(data / "classes.db",
        "INSERT INTO handins (code, id, record) VALUES ('" + code + "', 7, '{oops'), ('" + code + "', 8, "
        "'{\"id\":8,\"time_ms\":0,\"student\":\"Eve\",\"answer\":\"x\",\"quantity\":\"total\",\"value\":1,\"lesson\":\"\","
        "\"steps\":1,\"analysis\":\"\",\"checked\":false}');"
        "INSERT INTO activity (code, seq, time_ms, kind, student, detail) VALUES ('" + code + "', 900, 0, 'edit', 'Eve', "
        "hex(zeroblob(4000)));"
        "INSERT INTO records (code, token_hash, ended_ms, expires_ms, log_dropped) VALUES ('QQQQQ9', 'not-a-hash', NULL, 0, 0)");
    {
        ServerProcess srv(data, args);
        const std::string log = read_file(srv.log_path);
        CHECK(log.find("records of class \"QQQQQ9\" rejected and deleted: token_hash is not 64 hex digits") != std::string::npos);
        CHECK(log.find("records of class " + code + ": 1 activity rows of the wrong types or over 1024 bytes; deleted") != std::string::npos);
        CHECK(log.find("records of class " + code + ": 2 hand-ins beyond --max-handins 2; left out") != std::string::npos);
        int status = 0;
        const std::vector<std::string> rows = csv_rows(srv.http_port, code, "handins", token, status);
        REQUIRE(status == 200);
        REQUIRE(rows.size() == 2);
        CHECK(rows[0].find(",Ada,try 0,") != std::string::npos);
        CHECK(rows[1].find(",Ada,try 1,") != std::string::npos);
        // The class ends; with --retention-days 0 its records leave memory and the database.
        httplib::Client http("127.0.0.1", srv.http_port);
        auto ended = http.Post(("/api/classes/" + code + "/end").c_str(), json{{"token", token}}.dump(), "application/json");
        REQUIRE(ended);
        REQUIRE(ended->status == 200);
        CHECK(wait_for([&] {
            return sql_number(data / "classes.db", "SELECT (SELECT COUNT(*) FROM handins) + (SELECT COUNT(*) FROM activity) + "
                                                   "(SELECT COUNT(*) FROM records)") == 0;
        }, 10.0));
        csv_rows(srv.http_port, code, "handins", token, status);
        CHECK(status == 404);
        REQUIRE(srv.stop() == 0);
    }
    ServerProcess srv(data, args);
    int status = 0;
    csv_rows(srv.http_port, code, "activity", token, status);
    CHECK(status == 404);
}
