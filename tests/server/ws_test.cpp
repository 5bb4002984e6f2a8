// hooke-server WebSocket sessions over loopback with a Beast client: frames bit-identical to the
// core stepped the same number of steps, live edits, bad messages answered while streaming, class
// mode, Origin policy, every limit, newest-frame-only for slow clients, clean shutdown.
#include <doctest/doctest.h>

#include <httplib.h>

#include <nlohmann/json.hpp>
#include <cstdio>
#include <cstdlib>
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

/// Connect, consume the server's hello, load a scene and wait for its "loaded" event.
/// `timeout_s` bounds the wait for "loaded" (a big scene under the sanitizers takes seconds); it grows
/// with HOOKE_TEST_TIME_SCALE like the other waits.
std::unique_ptr<WsClient> open_with(int port, const std::string& scene_text, double timeout_s = 5.0) {
    auto c = std::make_unique<WsClient>(port);
    REQUIRE(c->event("hello").is_object());
    c->send({{"type", "load"}, {"scene", json::parse(scene_text)}, {"req", "load"}});
    json loaded = c->event("loaded", scaled_s(timeout_s));
    REQUIRE(loaded.is_object());
    return c;
}

void check_frame_equals(const FrameView& f, const Simulation& sim) {
    REQUIRE(f.positions.size() == sim.state().x.size());
    bool same = true;
    for (std::size_t i = 0; i < f.positions.size(); ++i) same = same && f.positions[i] == static_cast<float>(sim.state().x[i]);
    CHECK(same);
    CHECK(f.hash == sim.hash());
    CHECK(f.t == sim.state().t);
    const Diagnostics d = sim.diagnostics();
    CHECK(f.diagnostics[6] == d.total);
    CHECK(f.diagnostics[16] == d.max_strain);
}

std::string metrics_text(int http_port) {
    httplib::Client cli("127.0.0.1", http_port);
    auto r = cli.Get("/metrics");
    return r ? r->body : "";
}

std::string lower(std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
}

double metric(const std::string& text, const std::string& name) {
    const auto p = text.find("\n" + name + " ");
    return p == std::string::npos ? -1 : std::stod(text.substr(p + name.size() + 2));
}

}  // namespace

TEST_CASE("a session's frames are bit-identical to a run of the same scene and dt") {
    const fs::path tmp = scratch_dir("ws_frames");
    ServerProcess srv(tmp / "data");
    auto c = open_with(srv.ws_port, top_scene());
    auto first = c->frame();
    REQUIRE(first);
    Simulation ref = Simulation::from_json_text(top_scene());
    check_frame_equals(*first, ref);

    c->send({{"type", "step"}, {"n", 4000}});
    auto stepped = c->frame();
    REQUIRE(stepped);
    ref.step(4000);
    check_frame_equals(*stepped, ref);

    // Real-time play: every streamed frame equals the core stepped to the frame's step count.
    c->send({{"type", "subscribe"}, {"rate_hz", 30}});
    c->send({{"type", "play"}});
    std::optional<FrameView> last;
    std::uint32_t prev_seq = stepped->sequence;
    for (int i = 0; i < 15; ++i) {
        auto f = c->frame();
        REQUIRE(f);
        CHECK(f->sequence > prev_seq);
        prev_seq = f->sequence;
        last = f;
    }
    REQUIRE(last);
    CHECK(last->status == 2);  // playing
    const auto steps = static_cast<std::uint64_t>(last->diagnostics[22]);
    REQUIRE(steps > 4000);
    ref.step(steps - 4000);
    check_frame_equals(*last, ref);

    // And the `hooke` CLI run of the same scene and dt for the same number of steps.
    const char* cli = std::getenv("HOOKE_CLI");
    REQUIRE(cli != nullptr);
    write_file(tmp / "top.json", top_scene());
    const std::string cmd = std::string(cli) + " hash " + (tmp / "top.json").string() + " --steps " + std::to_string(steps);
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    char out[128] = {0};
    const bool got = std::fgets(out, sizeof out, p) != nullptr;
    CHECK(pclose(p) == 0);
    REQUIRE(got);
    CHECK(std::string(out).substr(0, 16) == hash_hex(last->hash));
    // 15 frames at 30 Hz is about half a second of real time: the top at dt = 2.5e-4 runs 4000 steps/s.
    CHECK(last->t - stepped->t > 0.2);
    CHECK(last->t - stepped->t < 1.5);
}

TEST_CASE("a live edit changes the dynamics") {
    const fs::path tmp = scratch_dir("ws_edit");
    ServerProcess srv(tmp / "data");
    auto a = open_with(srv.ws_port, cube_scene());
    auto b = open_with(srv.ws_port, cube_scene());
    const json edit = {{"op", "set_spring"}, {"index", 0}, {"k", 2e4}, {"c", 1}};
    b->send({{"type", "edit"}, {"edit", edit}});
    json edited = b->event("edited");
    REQUIRE(edited.is_object());
    CHECK(edited["edits"][0] == edit);
    a->send({{"type", "step"}, {"n", 500}});
    b->send({{"type", "step"}, {"n", 500}});
    auto fa = a->frame(), fb = b->frame();
    REQUIRE(fa);
    REQUIRE(fb);
    // The frame after the step (frames are sent after every step message).
    while (fa->diagnostics[22] < 500) fa = a->frame();
    while (fb->diagnostics[22] < 500) fb = b->frame();
    CHECK(fa->hash != fb->hash);
    Simulation ref_a = Simulation::from_json_text(cube_scene());
    Simulation ref_b = Simulation::from_json_text(cube_scene());
    ref_b.apply_edit(edit);
    ref_a.step(500);
    ref_b.step(500);
    check_frame_equals(*fa, ref_a);
    check_frame_equals(*fb, ref_b);
}

TEST_CASE("malformed, unknown, out-of-range and oversized messages get errors; the session keeps streaming") {
    const fs::path tmp = scratch_dir("ws_errors");
    ServerProcess srv(tmp / "data");
    auto c = open_with(srv.ws_port, cube_scene());
    c->send({{"type", "subscribe"}, {"rate_hz", 60}});
    c->send({{"type", "play"}});
    auto f0 = c->frame();
    REQUIRE(f0);
    struct Case {
        std::string text;
        bool binary;
        std::string code, pointer;
    };
    const std::vector<Case> cases = {
        {"{\"type\":\"play\",", false, "bad_json", ""},
        {"{\"type\":\"teleport\"}", false, "unknown_type", "/type"},
        {"{\"type\":\"set_rate\",\"rate\":1e9}", false, "invalid", "/rate"},
        {"{\"type\":\"edit\",\"edit\":{\"op\":\"set_particle\",\"id\":\"p1\",\"m\":-2}}", false, "invalid", "/edit/m"},
        {"{\"type\":\"subscribe\",\"rate_hz\":100000}", false, "invalid", "/rate_hz"},
        {std::string((1 << 20) + 10, ' '), false, "too_large", ""},
        {std::string(3 << 20, 'x'), false, "too_large", ""},
        {std::string("\x01\x02\x03", 3), true, "invalid", ""},
    };
    for (const Case& k : cases) {
        CAPTURE(k.code);
        if (k.binary) c->send_binary(k.text);
        else c->send_text(k.text);
        json e = c->event("error");
        REQUIRE(e.is_object());
        CHECK(e["code"] == k.code);
        CHECK(e["pointer"] == k.pointer);
        CHECK_FALSE(e["message"].get<std::string>().empty());
    }
    // Still streaming, still the same run (time moved on).
    auto f1 = c->frame();
    auto f2 = c->frame();
    REQUIRE(f1);
    REQUIRE(f2);
    CHECK(f2->t > f1->t);
    CHECK(f1->t > f0->t);
    CHECK(f2->status == 2);
    CHECK(srv.stop() == 0);
}

TEST_CASE("class mode: students read-only, the teacher's edit reaches every student") {
    const fs::path tmp = scratch_dir("ws_class");
    ServerProcess srv(tmp / "data", {"--max-viewers", "3"});
    httplib::Client http("127.0.0.1", srv.http_port);
    auto created = http.Post("/api/classes", json{{"teacher_key", test_teacher_key}}.dump(), "application/json");
    REQUIRE(created);
    const json cls = json::parse(created->body);
    const std::string code = cls["code"], token = cls["token"];

    WsClient teacher(srv.ws_port);
    teacher.event("hello");
    teacher.send({{"type", "host"}, {"class", code}, {"token", std::string(64, '0')}});
    CHECK(teacher.event("error")["code"] == "forbidden");
    teacher.send({{"type", "host"}, {"class", "ZZZZZZ"}, {"token", token}});
    CHECK(teacher.event("error")["code"] == "not_found");
    teacher.send({{"type", "host"}, {"class", code}, {"token", token}});
    json joined = teacher.event("class");
    CHECK(joined["role"] == "teacher");
    teacher.send({{"type", "load"}, {"scene", json::parse(cube_scene())}});
    REQUIRE(teacher.event("loaded").is_object());

    std::vector<std::unique_ptr<WsClient>> students;
    for (int i = 0; i < 3; ++i) {
        auto s = std::make_unique<WsClient>(srv.ws_port);
        s->event("hello");
        // Join codes are case-insensitive.
        s->send({{"type", "join"}, {"class", i == 0 ? lower(code) : code}});
        json j = s->event("class");
        CHECK(j["role"] == "viewer");
        json loaded = s->event("loaded");
        REQUIRE(loaded.is_object());
        CHECK(loaded["ids"].size() == 8);
        students.push_back(std::move(s));
    }
    WsClient extra(srv.ws_port);
    extra.event("hello");
    extra.send({{"type", "join"}, {"class", code}});
    json full = extra.event("error");
    CHECK(full["code"] == "limit");

    // A student's edit is refused and changes nothing.
    students[0]->send({{"type", "edit"}, {"edit", {{"op", "set_spring"}, {"index", 0}, {"k", 1}}}});
    json ro = students[0]->event("error");
    CHECK(ro["code"] == "read_only");
    students[1]->send({{"type", "play"}});
    CHECK(students[1]->event("error")["code"] == "read_only");

    teacher.send({{"type", "edit"}, {"edit", {{"op", "set_spring"}, {"index", 0}, {"k", 3e4}}}});
    json te = teacher.event("edited");
    REQUIRE(te.is_object());
    const auto revision = te["revision"].get<std::uint64_t>();
    for (auto& s : students) {
        json e = s->event("edited");
        REQUIRE(e.is_object());
        CHECK(e["edits"][0]["k"] == 3e4);
        CHECK(e["revision"] == revision);
    }

    // Play: every student receives the teacher's session frames, with the teacher's revision.
    teacher.send({{"type", "play"}});
    for (auto& s : students) {
        std::optional<FrameView> f;
        for (int i = 0; i < 5; ++i) f = s->frame();
        REQUIRE(f);
        CHECK(f->revision == static_cast<std::uint32_t>(revision));
        CHECK(f->status == 2);
        CHECK(f->t > 0);
    }
    const std::string m = metrics_text(srv.http_port);
    CHECK(metric(m, "hooke_viewers") == 3);
}

TEST_CASE("Origin is checked") {
    const fs::path tmp = scratch_dir("ws_origin");
    ServerProcess srv(tmp / "data", {"--allow-origin", "http://class.example.org"});
    CHECK_THROWS(WsClient(srv.ws_port, "http://evil.example.com"));
    CHECK_THROWS(WsClient(srv.ws_port, "null"));
    WsClient same_host(srv.ws_port, "http://127.0.0.1:" + std::to_string(srv.http_port));
    CHECK(same_host.event("hello").is_object());
    WsClient allowed(srv.ws_port, "http://class.example.org");
    CHECK(allowed.event("hello").is_object());
    CHECK_THROWS(WsClient(srv.ws_port, "", "/elsewhere"));
}

TEST_CASE("limits: sessions, particles, springs, messages per second") {
    const fs::path tmp = scratch_dir("ws_limits");
    ServerProcess srv(tmp / "data", {"--max-sessions", "2", "--max-particles", "10", "--max-springs", "30",
                                     "--max-messages-per-s", "5"});
    WsClient a(srv.ws_port), b(srv.ws_port);
    a.event("hello");
    b.event("hello");
    // The first message that needs a simulation opens a private session: two are allowed.
    a.send({{"type", "pause"}});
    CHECK(a.event("error")["code"] == "not_loaded");
    b.send({{"type", "pause"}});
    CHECK(b.event("error")["code"] == "not_loaded");
    {
        WsClient c(srv.ws_port);
        c.event("hello");
        c.send({{"type", "load"}, {"scene", json::parse(cube_scene())}, {"req", 3}});
        json e = c.event("error");
        CHECK(e["code"] == "limit");
        CHECK(e["req"] == 3);
        c.send({{"type", "ping"}, {"t", 5}});  // the connection stays usable
        CHECK(c.event("pong")["t"] == 5);
    }
    // 14 particles > 10 and 37 springs > 30 (the top); the cube fits (8, 28).
    a.send({{"type", "load"}, {"scene", json::parse(top_scene())}});
    json e = a.event("error");
    CHECK(e["code"] == "limit");
    CHECK(e["pointer"] == "/scene/particles");
    json cube = json::parse(cube_scene());
    for (int i = 0; i < 3; ++i) cube["springs"].push_back(cube["springs"][i]);
    a.send({{"type", "load"}, {"scene", cube}});
    e = a.event("error");
    CHECK(e["code"] == "limit");
    CHECK(e["pointer"] == "/scene/springs");
    a.send({{"type", "load"}, {"scene", json::parse(cube_scene())}});
    CHECK(a.event("loaded").is_object());

    // Message rate: a burst of 20 pings with a bucket of 5: some pongs, then one rate_limited error.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    for (int i = 0; i < 20; ++i) b.send({{"type", "ping"}, {"t", i}});
    b.send({{"type", "ping"}, {"t", 99}});
    int pongs = 0, limited = 0;
    for (int i = 0; i < 40; ++i) {
        auto m = b.read(1.0);
        if (!m) break;
        json ev = json::parse(m->data);
        if (ev["type"] == "pong") ++pongs;
        if (ev["type"] == "error" && ev["code"] == "rate_limited") ++limited;
    }
    CHECK(pongs >= 5);
    CHECK(pongs < 21);
    CHECK(limited == 1);
}

TEST_CASE("a slow client gets the newest frame, never an unbounded queue") {
    const fs::path tmp = scratch_dir("ws_slow");
    ServerProcess srv(tmp / "data");
    CubeParams p;
    p.lattice = 12;  // 2197 particles: frames of about 26 KB, 3 MB/s at 120 Hz
    const std::string big = scene_to_json_text(make_cube(p));
    auto c = open_with(srv.ws_port, big, 60.0);
    c->send({{"type", "set_rate"}, {"rate", 0.001}});  // keep the server's CPU free
    c->send({{"type", "subscribe"}, {"rate_hz", 120}});
    c->send({{"type", "play"}});
    std::this_thread::sleep_for(std::chrono::seconds(5));  // not reading: more than the socket buffers hold
    c->send({{"type", "pause"}});
    std::uint32_t first = 0, last = 0;
    int frames = 0;
    while (auto m = c->read(1.0)) {
        if (!m->binary) continue;
        auto f = decode_frame(reinterpret_cast<const std::uint8_t*>(m->data.data()), m->data.size());
        REQUIRE(f);
        if (frames == 0) first = f->sequence;
        last = f->sequence;
        ++frames;
    }
    const std::string m = metrics_text(srv.http_port);
    CHECK(metric(m, "hooke_frames_dropped_total") > 0);
    // Frames were skipped (the sequence has gaps), not queued without bound.
    CHECK(frames > 0);
    CHECK(static_cast<std::uint32_t>(frames) < last - first + 1);
}

TEST_CASE("every lesson of the lessons folder loads over WebSocket") {
    const fs::path tmp = scratch_dir("ws_lessons");
    ServerProcess srv(tmp / "data");
    httplib::Client http("127.0.0.1", srv.http_port);
    auto list = http.Get("/api/lessons");
    REQUIRE(list);
    const json lessons = json::parse(list->body);
    REQUIRE(lessons.size() >= 1);
    WsClient c(srv.ws_port);
    c.event("hello");
    for (const auto& l : lessons) {
        CAPTURE(l["id"].get<std::string>());
        c.send({{"type", "load"}, {"lesson", l["id"]}});
        // A load runs the advisor's pilot runs before it answers: seconds for the irregular object.
        json loaded = c.event("loaded", scaled_s(60));
        REQUIRE(loaded.is_object());
        CHECK(loaded["source"]["lesson"] == l["id"]);
        auto lesson = http.Get(("/api/lessons/" + l["id"].get<std::string>()).c_str());
        REQUIRE(lesson);
        CHECK(loaded["ids"].size() == json::parse(lesson->body)["scene"]["particles"].size());
        auto f = c.frame();
        REQUIRE(f);
        CHECK(f->n == loaded["ids"].size());
    }
}

TEST_CASE("SIGTERM closes sessions and exits cleanly") {
    const fs::path tmp = scratch_dir("ws_shutdown");
    ServerProcess srv(tmp / "data");
    auto a = open_with(srv.ws_port, cube_scene());
    a->send({{"type", "play"}});
    REQUIRE(a->frame());
    CHECK(srv.stop() == 0);
    // The connection ends with a close (no hang).
    bool closed = false;
    for (int i = 0; i < 200 && !closed; ++i) closed = !a->read(2.0).has_value();
    CHECK(closed);
    const std::string log = read_file(srv.log_path);
    CHECK(log.find("shutdown complete") != std::string::npos);
}
