// hooke-server over HTTP on loopback: config, health, metrics, lessons, scene validation and
// storage (restart and kill -9), headless runs (same CSV as `hooke run`), classes, static files
// (MIME types, path traversal refused).
#include <doctest/doctest.h>

#include <httplib.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <regex>

#include "support/server_process.hpp"
#include "support/server_util.hpp"

using namespace hooke::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// A minimal valid lesson.json (see hooke/lesson.hpp).
std::string lesson_json(const std::string& id, const std::string& title, const std::string& topic, double order) {
    return json{{"id", id}, {"title", title}, {"topic", topic}, {"order", order}, {"level", "school"}, {"minutes", 20},
                {"goals", {"one", "two"}}, {"generator", {{"preset", "cube"}, {"args", json::object()}}},
                {"analysis", {{"kind", "pendulum"}, {"duration", 1}}}, {"hash_steps", 10},
                {"observables", {{{"name", "period"}, {"label", "period"}, {"unit", "s"}}}}}
        .dump();
}

fs::path make_lessons(const fs::path& dir) {
    write_file(dir / "01-cube" / "scene.json", cube_scene());
    write_file(dir / "01-cube" / "lesson.json", lesson_json("01-cube", "Cube pendulum", "oscillations", 40));
    write_file(dir / "01-cube" / "lesson.md", "# Cube pendulum\n\nWatch the period.\n");
    write_file(dir / "01-cube" / "teacher.md", "# Cube pendulum: teacher's notes\n\nThe period is 2.56 s.\n");
    write_file(dir / "01-cube" / "expected.json", R"({"period": 2.5552})");
    write_file(dir / "02-top" / "scene.json", top_scene());
    write_file(dir / "02-top" / "lesson.json", lesson_json("02-top", "Spinning top", "rotation", 10));
    write_file(dir / "02-top" / "lesson.md", "# Spinning top\n");
    // course order, not id order: a later folder of an earlier topic comes first
    write_file(dir / "09-spring" / "scene.json", cube_scene());
    write_file(dir / "09-spring" / "lesson.json", lesson_json("09-spring", "Mass on a spring", "oscillations", 5));
    // a lesson.json with an error is left out (and cannot be loaded), the others still are served
    write_file(dir / "03-broken" / "scene.json", cube_scene());
    write_file(dir / "03-broken" / "lesson.json", R"({"id": "03-broken", "title": 5})");
    write_file(dir / "04-no-meta" / "scene.json", cube_scene());  // no lesson.json: not a lesson
    write_file(dir / "notes" / "scene.json", "{}");  // not a lesson id: ignored
    return dir;
}

json get_json(httplib::Client& cli, const std::string& path, int expect_status = 200) {
    auto res = cli.Get(path.c_str());
    REQUIRE(res);
    CHECK(res->status == expect_status);
    return json::parse(res->body);
}

}  // namespace

TEST_CASE("config, health, metrics and lessons") {
    const fs::path tmp = scratch_dir("http_basic");
    ServerProcess srv(tmp / "data", {"--lessons-dir", make_lessons(tmp / "lessons").string(), "--max-viewers", "7"});
    httplib::Client cli("127.0.0.1", srv.http_port);

    json cfg = get_json(cli, "/api/config");
    CHECK(cfg["ws_port"] == srv.ws_port);
    CHECK(cfg["protocol"] == 1);
    CHECK(cfg["limits"]["max_viewers"] == 7);
    CHECK(cfg["limits"]["max_message_bytes"] == 1 << 20);
    CHECK(get_json(cli, "/healthz")["status"] == "ok");

    auto m = cli.Get("/metrics");
    REQUIRE(m);
    CHECK(m->get_header_value("Content-Type").find("text/plain") == 0);
    for (const char* name : {"hooke_sessions ", "hooke_viewers ", "hooke_frames_sent_total ", "hooke_step_seconds_total ",
                             "hooke_frames_dropped_total "})
        CHECK(m->body.find(name) != std::string::npos);

    json list = get_json(cli, "/api/lessons");
    REQUIRE(list.size() == 3);
    CHECK(list[0]["id"] == "09-spring");
    CHECK(list[1]["id"] == "01-cube");
    CHECK(list[1]["title"] == "Cube pendulum");
    CHECK(list[1]["topic"] == "oscillations");
    CHECK(list[1]["order"] == 40);
    CHECK(list[2]["id"] == "02-top");
    CHECK(list[2]["topic"] == "rotation");
    json lesson = get_json(cli, "/api/lessons/01-cube");
    CHECK(lesson["title"] == "Cube pendulum");
    CHECK(lesson["scene"]["particles"].size() == 8);
    CHECK(lesson["lesson"].get<std::string>().find("Watch the period") != std::string::npos);
    CHECK(lesson["teacher"].get<std::string>().find("2.56 s") != std::string::npos);
    CHECK(lesson["meta"]["minutes"] == 20);
    CHECK(lesson["expected"]["period"] == 2.5552);
    CHECK(get_json(cli, "/api/lessons/02-top")["teacher"] == "");
    get_json(cli, "/api/lessons/03-broken", 404);
    get_json(cli, "/api/lessons/04-no-meta", 404);
    get_json(cli, "/api/lessons/99-none", 404);
    get_json(cli, "/api/lessons/notes", 404);
    CHECK(srv.stop() == 0);
}

TEST_CASE("scene validation reports JSON pointers") {
    const fs::path tmp = scratch_dir("http_validate");
    ServerProcess srv(tmp / "data");
    httplib::Client cli("127.0.0.1", srv.http_port);
    auto ok = cli.Post("/api/scenes/validate", cube_scene(), "application/json");
    REQUIRE(ok);
    CHECK(json::parse(ok->body)["valid"] == true);
    json bad_scene = json::parse(cube_scene());
    bad_scene["springs"][3]["k"] = -5;
    auto bad = cli.Post("/api/scenes/validate", bad_scene.dump(), "application/json");
    REQUIRE(bad);
    json r = json::parse(bad->body);
    CHECK(r["valid"] == false);
    REQUIRE(r["errors"].size() >= 1);
    CHECK(r["errors"][0]["pointer"] == "/springs/3/k");
    auto garbage = cli.Post("/api/scenes/validate", "{oops", "application/json");
    REQUIRE(garbage);
    CHECK(json::parse(garbage->body)["valid"] == false);
}

TEST_CASE("saved scenes survive a restart and kill -9") {
    const fs::path tmp = scratch_dir("http_store");
    std::string id1, id2;
    const std::string scene = cube_scene();
    {
        ServerProcess srv(tmp / "data");
        httplib::Client cli("127.0.0.1", srv.http_port);
        auto res = cli.Post("/api/scenes", scene, "application/json");
        REQUIRE(res);
        CHECK(res->status == 201);
        id1 = json::parse(res->body)["id"];
        CHECK(std::regex_match(id1, std::regex("[a-z0-9]{8}")));
        auto got = cli.Get(("/api/scenes/" + id1).c_str());
        REQUIRE(got);
        CHECK(got->body == scene);
        json bad = json::parse(scene);
        bad["particles"][1]["m"] = 0;
        auto rej = cli.Post("/api/scenes", bad.dump(), "application/json");
        REQUIRE(rej);
        CHECK(rej->status == 422);
        CHECK(json::parse(rej->body)["errors"][0]["pointer"] == "/particles/1/m");
        auto missing = cli.Get("/api/scenes/zzzzzzzz");
        REQUIRE(missing);
        CHECK(missing->status == 404);
        CHECK(srv.stop() == 0);  // clean SIGTERM shutdown
    }
    {
        ServerProcess srv(tmp / "data");
        httplib::Client cli("127.0.0.1", srv.http_port);
        auto got = cli.Get(("/api/scenes/" + id1).c_str());
        REQUIRE(got);
        CHECK(got->status == 200);
        CHECK(got->body == scene);
        auto res = cli.Post("/api/scenes", top_scene(), "application/json");
        REQUIRE(res);
        REQUIRE(res->status == 201);
        id2 = json::parse(res->body)["id"];
        srv.kill_now();  // SIGKILL right after the acknowledgement
    }
    {
        ServerProcess srv(tmp / "data");
        httplib::Client cli("127.0.0.1", srv.http_port);
        auto got1 = cli.Get(("/api/scenes/" + id1).c_str());
        auto got2 = cli.Get(("/api/scenes/" + id2).c_str());
        REQUIRE(got1);
        REQUIRE(got2);
        CHECK(got1->body == scene);
        CHECK(got2->status == 200);
        CHECK(got2->body == top_scene());
    }
}

TEST_CASE("POST /api/runs returns the CSV of `hooke run`") {
    const fs::path tmp = scratch_dir("http_runs");
    ServerProcess srv(tmp / "data", {"--max-run-duration", "2", "--max-run-rows", "1000"});
    httplib::Client cli("127.0.0.1", srv.http_port);
    cli.set_read_timeout(60, 0);
    json body = {{"scene", json::parse(cube_scene())}, {"duration", 0.05}, {"every", 0.01}, {"track", {"p6"}}};
    auto res = cli.Post("/api/runs", body.dump(), "application/json");
    REQUIRE(res);
    REQUIRE(res->status == 200);
    CHECK(res->get_header_value("X-Hooke-Status") == "ok");
    const std::string& csv = res->body;
    CHECK(csv.rfind("t,kinetic,spring,gravity,contact,dissipated,total,px,py,pz,Lx,Ly,Lz,comx,comy,comz,max_strain,"
                    "x_p6,y_p6,z_p6\n", 0) == 0);
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 7);  // header + t = 0, 0.01, ..., 0.05

    // Same scene through the CLI: identical text.
    const char* cli_bin = std::getenv("HOOKE_CLI");
    REQUIRE(cli_bin != nullptr);
    write_file(tmp / "cube.json", cube_scene());
    const std::string cmd = std::string(cli_bin) + " run " + (tmp / "cube.json").string() +
                            " --duration 0.05 --every 0.01 --track p6 --csv " + (tmp / "cli.csv").string();
    REQUIRE(std::system(cmd.c_str()) == 0);
    CHECK(read_file(tmp / "cli.csv") == csv);

    body["format"] = "json";
    auto js = cli.Post("/api/runs", body.dump(), "application/json");
    REQUIRE(js);
    json r = json::parse(js->body);
    CHECK(r["columns"].size() == 20);
    CHECK(r["rows"].size() == 6);
    CHECK(r["status"] == "ok");

    // Limits: simulated duration, rows; bad fields name their pointer.
    auto too_long = cli.Post("/api/runs", json{{"scene", json::parse(cube_scene())}, {"duration", 5}}.dump(), "application/json");
    REQUIRE(too_long);
    CHECK(too_long->status == 400);
    CHECK(json::parse(too_long->body)["error"]["code"] == "limit");
    auto too_many_rows = cli.Post("/api/runs", json{{"scene", json::parse(cube_scene())}, {"duration", 1}}.dump(), "application/json");
    REQUIRE(too_many_rows);
    CHECK(too_many_rows->status == 400);
    CHECK(json::parse(too_many_rows->body)["error"]["code"] == "limit");
    auto unknown = cli.Post("/api/runs", json{{"scene", json::parse(cube_scene())}, {"speed", 1}}.dump(), "application/json");
    REQUIRE(unknown);
    CHECK(json::parse(unknown->body)["error"]["pointer"] == "/speed");
    json bad = json::parse(cube_scene());
    bad["springs"][2]["c"] = -1;
    auto rej = cli.Post("/api/runs", json{{"scene", bad}}.dump(), "application/json");
    REQUIRE(rej);
    CHECK(rej->status == 422);
    CHECK(json::parse(rej->body)["error"]["pointer"] == "/scene/springs/2/c");
}

TEST_CASE("classes: join code, secret token never logged, class limit") {
    const fs::path tmp = scratch_dir("http_classes");
    std::string token;
    {
        ServerProcess srv(tmp / "data", {"--max-classes", "2"});
        httplib::Client cli("127.0.0.1", srv.http_port);
        const std::string key = json{{"teacher_key", test_teacher_key}}.dump();
        auto a = cli.Post("/api/classes", key, "application/json");
        auto b = cli.Post("/api/classes", key, "application/json");
        auto c = cli.Post("/api/classes", key, "application/json");
        REQUIRE(a);
        REQUIRE(b);
        REQUIRE(c);
        CHECK(a->status == 201);
        json ja = json::parse(a->body), jb = json::parse(b->body);
        CHECK(std::regex_match(ja["code"].get<std::string>(), std::regex("[A-HJ-NP-Z2-9]{6}")));
        CHECK(std::regex_match(ja["token"].get<std::string>(), std::regex("[0-9a-f]{64}")));
        CHECK(ja["code"] != jb["code"]);
        CHECK(ja["token"] != jb["token"]);
        CHECK(c->status == 429);
        CHECK(json::parse(c->body)["error"]["code"] == "limit");
        token = ja["token"];
        CHECK(srv.stop() == 0);
        const std::string log = read_file(srv.log_path);
        CHECK(log.find(ja["code"].get<std::string>()) != std::string::npos);
        CHECK(log.find(token) == std::string::npos);
        CHECK(log.find(jb["token"].get<std::string>()) == std::string::npos);
    }
}

TEST_CASE("static files: MIME types, wasm, and no path outside the web root") {
    const fs::path tmp = scratch_dir("http_static");
    const fs::path root = tmp / "site" / "web";
    write_file(root / "index.html", "<!doctype html><title>hooke</title>");
    const std::string wasm("\0asm\1\0\0\0", 8);
    write_file(root / "assets" / "hooke.wasm", wasm);
    write_file(root / "assets" / "app.js", "export {};");
    write_file(root / "assets" / "style.css", "body{}");
    write_file(tmp / "site" / "secret.txt", "TOP-SECRET");
    fs::create_symlink(tmp / "site" / "secret.txt", root / "link.txt");
    ServerProcess srv(tmp / "data", {"--web-root", root.string()});
    httplib::Client cli("127.0.0.1", srv.http_port);

    auto index = cli.Get("/");
    REQUIRE(index);
    CHECK(index->status == 200);
    CHECK(index->get_header_value("Content-Type") == "text/html; charset=utf-8");
    auto w = cli.Get("/assets/hooke.wasm");
    REQUIRE(w);
    CHECK(w->status == 200);
    CHECK(w->get_header_value("Content-Type") == "application/wasm");
    CHECK(w->body == wasm);
    auto js = cli.Get("/assets/app.js");
    REQUIRE(js);
    CHECK(js->get_header_value("Content-Type").rfind("text/javascript", 0) == 0);
    auto css = cli.Get("/assets/style.css");
    REQUIRE(css);
    CHECK(css->get_header_value("Content-Type").rfind("text/css", 0) == 0);
    auto missing = cli.Get("/assets/nope.js");
    REQUIRE(missing);
    CHECK(missing->status == 404);

    for (const char* target : {"/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt",
                               "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt", "/assets/%2e%2e/%2e%2e/secret.txt",
                               "/%252e%252e/secret.txt", "/..%5csecret.txt", "/..\\secret.txt", "/link.txt",
                               "/assets/..%2f..%2fsecret.txt", "/.%2e/secret.txt"}) {
        CAPTURE(target);
        const std::string res = raw_http(srv.http_port, std::string("GET ") + target +
                                                            " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
        const int status = raw_status(res);
        CHECK(status >= 400);
        CHECK(status < 500);
        CHECK(res.find("TOP-SECRET") == std::string::npos);
    }
}

TEST_CASE("a number out of the range of a double is an error, not a crash") {
    const fs::path tmp = scratch_dir("http_overflow");
    ServerProcess srv(tmp / "data");
    httplib::Client cli("127.0.0.1", srv.http_port);
    std::string scene = cube_scene();
    scene.replace(scene.find("\"m\": "), 5, "\"m\": 1e99999, \"z\": ");
    for (const char* path : {"/api/scenes/validate", "/api/scenes"}) {
        auto r = cli.Post(path, scene, "application/json");
        REQUIRE(r);
        CHECK(r->status < 500);
        CHECK(r->body.find("\"pointer\"") != std::string::npos);
    }
    auto h = cli.Get("/healthz");
    REQUIRE(h);
    CHECK(h->status == 200);
}
