// Attacks on hooke-server as a student on the LAN would try them, over real sockets on 127.0.0.1,
// each bounded in count and time, each with the exact answer the server must give (docs/server.md
// "Security"). After every attack the server still answers and exits cleanly on SIGTERM.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>

#include <httplib.h>

#include <atomic>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/server_process.hpp"
#include "support/server_util.hpp"
#include "support/ws_client.hpp"

using namespace hooke;
using namespace hooke::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string nested(std::size_t levels, const std::string& inner = "0") {
    return std::string(levels, '[') + inner + std::string(levels, ']');
}

/// A connected TCP socket to 127.0.0.1:port (the caller closes it).
int connect_raw(int port) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    return fd;
}

void send_all(int fd, const std::string& s) {
    std::size_t sent = 0;
    while (sent < s.size()) {
        const ssize_t n = ::send(fd, s.data() + sent, s.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) return;
        sent += static_cast<std::size_t>(n);
    }
}

/// Everything the server sends until it closes or `timeout_s` passes.
std::string read_all(int fd, double timeout_s) {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    char buf[4096];
    while (std::chrono::steady_clock::now() < end) {
        pollfd p{fd, POLLIN, 0};
        const int ms = static_cast<int>(std::chrono::duration<double, std::milli>(end - std::chrono::steady_clock::now()).count());
        if (poll(&p, 1, std::max(ms, 1)) <= 0) continue;
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
}

json body_of(const std::string& response) {
    const auto p = response.find("\r\n\r\n");
    if (p == std::string::npos) return nullptr;
    return json::parse(response.substr(p + 4), nullptr, false);
}

std::string post(int port, const std::string& path, const std::string& body, const std::string& extra = "",
                 const std::string& type = "application/json", long timeout_s = 5) {
    return raw_http(port, "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + type +
                              "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n" + extra +
                              "Connection: close\r\n\r\n" + body,
                    timeout_s);
}

std::string key_body() { return json{{"teacher_key", test_teacher_key}}.dump(); }

bool healthy(int http_port) {
    const std::string r = raw_http(http_port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    return raw_status(r) == 200 && body_of(r)["status"] == "ok";
}

}  // namespace

TEST_CASE("JSON nested beyond 64 levels is refused over WebSocket and HTTP; 64 levels are read") {
    const fs::path tmp = scratch_dir("attack_deep");
    ServerProcess srv(tmp / "data");
    WsClient c(srv.ws_port);
    REQUIRE(c.event("hello").is_object());
    // 100000 levels, 200 kB: far under the message limit; a recursive parser would overflow the stack.
    c.send_text(nested(100000));
    json e = c.event("error");
    CHECK(e["code"] == "too_deep");
    CHECK(e["message"].get<std::string>().find("64") != std::string::npos);
    c.send_text("{\"type\":\"load\",\"scene\":" + nested(100000, "{}") + "}");
    CHECK(c.event("error")["code"] == "too_deep");
    c.send_text("{\"type\":\"load\",\"scene\":" + json(nested(5000)).dump() + "}");  // a scene given as text
    e = c.event("error");
    CHECK(e["code"] == "too_deep");
    CHECK(e["pointer"] == "/scene");
    // Exactly at the limit: the message object plus 63 arrays is read (and fails on its field).
    c.send_text("{\"type\":\"ping\",\"t\":" + nested(63) + "}");
    e = c.event("error");
    CHECK(e["code"] == "invalid");
    CHECK(e["pointer"] == "/t");
    c.send_text("{\"type\":\"ping\",\"t\":" + nested(64) + "}");
    CHECK(c.event("error")["code"] == "too_deep");
    c.send({{"type", "ping"}, {"t", 7}});
    CHECK(c.event("pong")["t"] == 7);

    // The same over HTTP: runs, scene validation and saving.
    std::string r = post(srv.http_port, "/api/runs", "{\"scene\":" + nested(100000, "{}") + "}");
    CHECK(raw_status(r) == 400);
    CHECK(body_of(r)["error"]["code"] == "too_deep");
    r = post(srv.http_port, "/api/scenes/validate", nested(100000));
    CHECK(raw_status(r) == 400);
    CHECK(body_of(r)["error"]["code"] == "too_deep");
    r = post(srv.http_port, "/api/scenes", nested(100000));
    CHECK(raw_status(r) == 400);
    CHECK(body_of(r)["error"]["code"] == "too_deep");
    CHECK(healthy(srv.http_port));
    CHECK(srv.stop() == 0);
}

TEST_CASE("a huge step and repeated heavy messages of one session do not hold up another session") {
    const fs::path tmp = scratch_dir("attack_heavy");
    ServerProcess srv(tmp / "data");
    CubeParams p;
    p.lattice = 10;  // 1331 particles; compact JSON just under the 1 MiB message limit
    const std::string big = scene_to_json_text(make_cube(p), -1);
    REQUIRE(big.size() < (1u << 20));
    WsClient attacker(srv.ws_port), victim(srv.ws_port);
    attacker.event("hello");
    victim.event("hello");
    victim.send({{"type", "load"}, {"scene", json::parse(cube_scene())}});
    REQUIRE(victim.event("loaded").is_object());
    attacker.send_text("{\"type\":\"load\",\"scene\":" + big + "}");
    REQUIRE(attacker.event("loaded", scaled_s(30)).is_object());
    // The largest step allowed: 100000 steps of 1331 particles takes many seconds of CPU.
    attacker.send({{"type", "step"}, {"n", 100000}, {"req", "big"}});
    for (int i = 0; i < 5; ++i) attacker.send({{"type", "advise"}});
    attacker.send_text("{\"type\":\"load\",\"scene\":" + big + "}");
    // While that runs, the victim's pings are all answered, and its own step completes.
    for (int i = 0; i < 20; ++i) {
        victim.send({{"type", "ping"}, {"t", i}});
        json pong = victim.event("pong", 5);
        REQUIRE(pong.is_object());
        CHECK(pong["t"] == i);
    }
    victim.send({{"type", "step"}, {"n", 10}});
    auto f = victim.frame(5);
    REQUIRE(f);
    CHECK(f->t == doctest::Approx(10 * 5e-4).epsilon(1e-12));  // PHYSICS.md 5: the cube's dt
    // (Before the steps were split across ticks and heavy messages moved to workers, the first
    // pong waited for the whole 100000-step message: tens of seconds.)
    attacker.send({{"type", "pause"}});  // cancels what is left of the step
    CHECK(healthy(srv.http_port));
    CHECK(srv.stop() == 0);
}

TEST_CASE("headless runs: a bounded queue answers 429 when full; the work budget refuses huge runs") {
    const fs::path tmp = scratch_dir("attack_runs");
    ServerProcess srv(tmp / "data", {"--max-concurrent-runs", "1", "--max-queued-runs", "0"});
    CubeParams p;
    p.lattice = 10;
    const json long_run = {{"scene", json::parse(scene_to_json_text(make_cube(p)))}, {"duration", 20}, {"every", 0.1}};
    // The long run holds the slot for seconds (tens under the sanitizers): its client waits for it.
    const auto start_long = [&] {
        return std::async(std::launch::async,
                          [&] { return post(srv.http_port, "/api/runs", long_run.dump(), "", "application/json", 120); });
    };
    auto first = start_long();
    bool refused = false;
    std::string second, first_answer;
    // Until the long run has taken the slot (its 1000-particle body is parsed before the gate, which
    // takes seconds under the sanitizers at -O0), the short runs go through: keep asking until one is
    // refused or the long run is over. A long run that reaches the gate while a short one holds the
    // slot is itself refused (no queue): it is sent again.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(100);
    while (!refused && std::chrono::steady_clock::now() < deadline) {
        if (first.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready) {
            first_answer = first.get();
            if (raw_status(first_answer) != 429) break;
            first = start_long();
            continue;
        }
        second = post(srv.http_port, "/api/runs", json{{"scene", json::parse(cube_scene())}, {"duration", 0.01}}.dump());
        refused = raw_status(second) == 429;
    }
    CHECK(refused);
    CHECK(body_of(second)["error"]["code"] == "busy");
    CHECK(second.find("Retry-After: 1") != std::string::npos);
    CHECK(healthy(srv.http_port));  // answered while the run slot is taken
    if (first.valid()) first_answer = first.get();
    CHECK(raw_status(first_answer) == 200);
    // Once the slot is free, a run goes through again.
    CHECK(raw_status(post(srv.http_port, "/api/runs", json{{"scene", json::parse(cube_scene())}, {"duration", 0.01}}.dump())) == 200);
    CHECK(srv.stop() == 0);

    const fs::path tmp2 = scratch_dir("attack_run_work");
    ServerProcess small(tmp2 / "data", {"--max-run-work", "1e6"});
    // The cube (8 particles + 28 springs) for 60 s at dt 5e-4: 120001 steps x 36 = 4.3e6 > 1e6.
    const std::string r = post(small.http_port, "/api/runs", json{{"scene", json::parse(cube_scene())}, {"duration", 60}, {"every", 0.1}}.dump());
    CHECK(raw_status(r) == 400);
    CHECK(body_of(r)["error"]["code"] == "limit");
    CHECK(body_of(r)["error"]["pointer"] == "/duration");
    CHECK(small.stop() == 0);
}

TEST_CASE("slow and idle HTTP clients time out, are capped per address, and /healthz stays up") {
    const fs::path tmp = scratch_dir("attack_slow");
    ServerProcess srv(tmp / "data", {"--header-timeout", "1", "--request-timeout", "2", "--http-threads", "2",
                                     "--max-connections-per-address", "12"});
    // Eight clients that send half a request head and stop: more than the API's threads.
    std::vector<int> slow;
    for (int i = 0; i < 8; ++i) {
        slow.push_back(connect_raw(srv.http_port));
        send_all(slow.back(), "GET /api/config HTTP/1.1\r\nHost: 127.0");
    }
    // Health and the API answer meanwhile (the front buffers requests; httplib never waits on them).
    CHECK(healthy(srv.http_port));
    httplib::Client cli("127.0.0.1", srv.http_port);
    auto cfg = cli.Get("/api/config");
    REQUIRE(cfg);
    CHECK(cfg->status == 200);
    // The head deadline: each slow client gets a JSON 408 and is closed.
    for (int fd : slow) {
        const std::string r = read_all(fd, 5);
        CHECK(raw_status(r) == 408);
        CHECK(body_of(r)["error"]["code"] == "timeout");
        close(fd);
    }
    // A body that never completes: 408 after the request deadline.
    int fd = connect_raw(srv.http_port);
    send_all(fd, "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{");
    std::string r = read_all(fd, 6);
    CHECK(raw_status(r) == 408);
    close(fd);

    // Per-address cap on both ports: the 13th open connection is answered 429 and closed.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the closed ones are released
    std::vector<int> idle;
    for (int i = 0; i < 12; ++i) idle.push_back(connect_raw(srv.http_port));
    fd = connect_raw(srv.http_port);
    r = read_all(fd, 3);
    CHECK(raw_status(r) == 429);
    CHECK(body_of(r)["error"]["code"] == "limit");
    close(fd);
    for (int i : idle) close(i);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::vector<std::unique_ptr<WsClient>> sockets;
    for (int i = 0; i < 12; ++i) sockets.push_back(std::make_unique<WsClient>(srv.ws_port));
    CHECK_THROWS(WsClient(srv.ws_port));
    fd = connect_raw(srv.ws_port);
    r = read_all(fd, 3);
    CHECK(raw_status(r) == 429);
    close(fd);
    sockets.clear();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    WsClient again(srv.ws_port);  // slots are given back on close
    CHECK(again.event("hello").is_object());
    CHECK(healthy(srv.http_port));
    CHECK(srv.stop() == 0);
}

TEST_CASE("classes need the teacher key; Origin and Host are checked; teachers end classes") {
    const fs::path tmp = scratch_dir("attack_classes");
    ServerProcess srv(tmp / "data", {"--max-join-attempts-per-min", "6"});
    // No key, a wrong key, a form-like body: nothing is created.
    std::string r = post(srv.http_port, "/api/classes", "");
    CHECK(raw_status(r) == 401);
    CHECK(body_of(r)["error"]["code"] == "unauthorized");
    r = post(srv.http_port, "/api/classes", json{{"teacher_key", "guess-guess"}}.dump());
    CHECK(raw_status(r) == 401);
    r = post(srv.http_port, "/api/classes", key_body(), "", "text/plain");
    CHECK(raw_status(r) == 415);
    // A page elsewhere (Origin), and DNS rebinding (Host naming the attacker's domain).
    r = post(srv.http_port, "/api/classes", key_body(), "Origin: http://evil.example.com\r\n");
    CHECK(raw_status(r) == 403);
    CHECK(body_of(r)["error"]["code"] == "forbidden");
    r = raw_http(srv.http_port, "POST /api/classes HTTP/1.1\r\nHost: evil.example.com\r\nOrigin: http://evil.example.com\r\n"
                                "Content-Type: application/json\r\nContent-Length: " + std::to_string(key_body().size()) +
                                "\r\nConnection: close\r\n\r\n" + key_body());
    CHECK(raw_status(r) == 403);
    httplib::Client cli("127.0.0.1", srv.http_port);
    auto m = cli.Get("/metrics");
    REQUIRE(m);
    CHECK(m->body.find("\nhooke_classes 0\n") != std::string::npos);

    // The key creates a class (same-origin page: Origin matches Host).
    r = post(srv.http_port, "/api/classes", key_body(), "Origin: http://127.0.0.1:" + std::to_string(srv.http_port) + "\r\n");
    REQUIRE(raw_status(r) == 201);
    const std::string code = body_of(r)["code"], token = body_of(r)["token"];

    // WebSocket DNS rebinding: Origin and Host both naming the attacker's host.
    CHECK_THROWS(WsClient(srv.ws_port, "http://evil.example.com", "/ws", "evil.example.com:" + std::to_string(srv.ws_port)));

    WsClient teacher(srv.ws_port), student(srv.ws_port);
    teacher.event("hello");
    student.event("hello");
    teacher.send({{"type", "host"}, {"class", code}, {"token", token}});
    CHECK(teacher.event("class")["role"] == "teacher");
    student.send({{"type", "join"}, {"class", code}});
    CHECK(student.event("class")["role"] == "viewer");

    // Guessing join codes: 6 per minute from one address, a burst of 2 (the two joins above).
    WsClient guesser(srv.ws_port);
    guesser.event("hello");
    guesser.send({{"type", "join"}, {"class", "ZZZZZZ"}});
    json e = guesser.event("error");
    CHECK(e["code"] == "rate_limited");
    CHECK(e["pointer"] == "/class");

    // Ending: a wrong token is refused, the right one ends it and releases its clients.
    r = post(srv.http_port, "/api/classes/" + code + "/end", json{{"token", std::string(64, '0')}}.dump());
    CHECK(raw_status(r) == 403);
    r = post(srv.http_port, "/api/classes/" + code + "/end", json{{"token", token}}.dump());
    CHECK(raw_status(r) == 200);
    CHECK(body_of(r)["ended"] == code);
    auto ended_event = [](WsClient& w) {
        for (int i = 0; i < 10; ++i) {
            json ev = w.event("class", 5);
            if (!ev.is_object() || ev.contains("ended")) return ev;
        }
        return json();
    };
    json ended = ended_event(student);
    CHECK(ended["ended"] == code);
    CHECK(ended["role"] == "solo");
    CHECK(ended_event(teacher)["ended"] == code);
    r = post(srv.http_port, "/api/classes/" + code + "/end", json{{"token", token}}.dump());
    CHECK(raw_status(r) == 404);
    CHECK(srv.stop() == 0);
}

TEST_CASE("a generated teacher key is written 0600 and printed once; idle classes expire") {
    const fs::path tmp = scratch_dir("attack_key");
    std::string key;
    {
        ServerProcess srv(tmp / "data", {no_teacher_key, "--class-idle-minutes", "0.02"});
        const auto p = srv.stdout_text.find("teacher key ");
        REQUIRE(p != std::string::npos);
        key = srv.stdout_text.substr(p + 12, 32);
        CHECK(read_file(tmp / "data" / "teacher-key") == key + "\n");
        struct stat st{};
        REQUIRE(stat((tmp / "data" / "teacher-key").c_str(), &st) == 0);
        CHECK((st.st_mode & 0777) == 0600);
        std::string r = post(srv.http_port, "/api/classes", json{{"teacher_key", key}}.dump());
        REQUIRE(raw_status(r) == 201);
        const std::string code = body_of(r)["code"];
        // Nobody joins: after 0.02 min (1.2 s) of idleness the class is gone.
        std::this_thread::sleep_for(std::chrono::milliseconds(2500));
        WsClient s(srv.ws_port);
        s.event("hello");
        s.send({{"type", "join"}, {"class", code}});
        CHECK(s.event("error")["code"] == "not_found");
        CHECK(srv.stop() == 0);
    }
    ServerProcess again(tmp / "data", {no_teacher_key});
    CHECK(again.stdout_text.find("teacher key") == std::string::npos);  // printed at first start only
    CHECK(raw_status(post(again.http_port, "/api/classes", json{{"teacher_key", key}}.dump())) == 201);
    CHECK(again.stop() == 0);
}

TEST_CASE("bad HTTP framing, encodings, ranges and bytes get JSON errors without internals") {
    const fs::path tmp = scratch_dir("attack_framing");
    const fs::path web = tmp / "web";
    write_file(web / "index.html", std::string(1000, 'a'));
    ServerProcess srv(tmp / "data", {"--web-root", web.string()});
    struct Case {
        const char* what;
        std::string request;
        int status;
        const char* code;
    };
    const std::string h = "Host: 127.0.0.1\r\nConnection: close\r\n";
    const std::vector<Case> cases = {
        {"CL with TE", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nContent-Length: 2\r\nTransfer-Encoding: chunked\r\n\r\n{}", 400, "bad_request"},
        {"two CL", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nContent-Length: 2\r\nContent-Length: 3\r\n\r\n{}", 400, "bad_request"},
        {"CL list", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nContent-Length: 2, 2\r\n\r\n{}", 400, "bad_request"},
        {"TE gzip", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nTransfer-Encoding: gzip, chunked\r\n\r\n0\r\n\r\n", 400, "bad_request"},
        {"bad chunk size", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n", 400, "bad_request"},
        {"gzip body", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nContent-Encoding: gzip\r\nContent-Length: 2\r\n\r\n{}", 415, "unsupported"},
        {"CL over limit", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nContent-Length: 99999999\r\n\r\n", 413, "too_large"},
        {"multi-range", "GET /index.html HTTP/1.1\r\n" + h + "Range: bytes=0-10,0-10,0-10\r\n\r\n", 416, "range"},
        {"invalid UTF-8 path", "GET /api/%FF%FE HTTP/1.1\r\n" + h + "\r\n", 400, "bad_request"},
        {"invalid UTF-8 body", "POST /api/runs HTTP/1.1\r\n" + h + "Content-Type: application/json\r\nContent-Length: 14\r\n\r\n{\"scene\":\"\xff\xfe\"}", 400, "bad_utf8"},
        {"unknown endpoint", "GET /api/nothing HTTP/1.1\r\n" + h + "\r\n", 404, "not_found"},
        {"HTTP/2 preface", "PRI * HTTP/2.0\r\n\r\n", 400, "bad_request"},
    };
    for (const Case& k : cases) {
        CAPTURE(k.what);
        const std::string r = raw_http(srv.http_port, k.request);
        CHECK(raw_status(r) == k.status);
        const json b = body_of(r);
        REQUIRE(b.is_object());
        CHECK(b["error"]["code"] == k.code);
        CHECK_FALSE(b["error"]["message"].get<std::string>().empty());
        CHECK(r.find("EXCEPTION_WHAT") == std::string::npos);
    }
    // One range is served as one copy.
    const std::string one = raw_http(srv.http_port, "GET /index.html HTTP/1.1\r\n" + h + "Range: bytes=0-9\r\n\r\n");
    CHECK(raw_status(one) == 206);
    CHECK(one.substr(one.find("\r\n\r\n") + 4) == std::string(10, 'a'));
    CHECK(healthy(srv.http_port));
    CHECK(srv.stop() == 0);
}

TEST_CASE("a WebSocket client that does not read is closed, its queue bounded") {
    const fs::path tmp = scratch_dir("attack_outbox");
    ServerProcess srv(tmp / "data", {"--max-outbox-bytes", "1048576"});
    CubeParams p;
    p.lattice = 10;  // 1331 particles: get_scene replies of several hundred kB
    const std::string scene = scene_to_json_text(make_cube(p));
    auto c = std::make_unique<WsClient>(srv.ws_port);
    c->event("hello");
    c->send_text("{\"type\":\"load\",\"scene\":" + scene + "}");
    REQUIRE(c->event("loaded", scaled_s(20)).is_object());
    c->send({{"type", "subscribe"}, {"rate_hz", 0}});
    // 150 scene requests without reading: tens of MB of replies, far beyond socket buffers + 1 MiB.
    for (int i = 0; i < 150; ++i) {
        c->send({{"type", "get_scene"}});
        if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // under the rate limit
    }
    std::this_thread::sleep_for(std::chrono::seconds(7));  // past the close grace period
    int replies = 0;
    while (auto m = c->read(2.0)) ++replies;
    CHECK(replies < 150);
    httplib::Client cli("127.0.0.1", srv.http_port);
    // The server closed the connection; its count reaches 0 once the close is done (seconds more on a
    // loaded machine under the sanitizers).
    auto m = cli.Get("/metrics");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(scaled_s(5));
    while (m && m->body.find("\nhooke_connections 0\n") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        m = cli.Get("/metrics");
    }
    REQUIRE(m);
    CHECK(m->body.find("\nhooke_refused_total 0\n") == std::string::npos);
    CHECK(m->body.find("\nhooke_connections 0\n") != std::string::npos);
    CHECK(srv.stop() == 0);
}
