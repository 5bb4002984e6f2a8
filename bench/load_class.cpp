// Load benchmark: N students watch one class session at R Hz for S seconds.
// Starts hooke-server on free loopback ports, creates a class, a teacher loads a lesson and plays,
// the students join by code. Reports frames received per student, latency from the frame header's
// send time (p50/p99/max), and the server's CPU use. Goal: every student >= 99 % of frames, p99 < 50 ms.
// usage: hooke_load_class [--students 200] [--classes 1] [--seconds 30] [--rate 30] [--lesson 02-top]
//                         [--sim-threads N]   (--students is per class)
#include <cstdio>
#include <cstring>
#include <map>
#include <thread>

#include "load_common.hpp"
#include "support/server_process.hpp"
#include "support/server_util.hpp"
#include "support/ws_client.hpp"

using namespace hooke;
using namespace hooke::bench;
using nlohmann::json;

int main(int argc, char** argv) {
    int students = 200, classes = 1;
    std::string sim_threads;
    double seconds = 30, rate = 30;
    std::string lesson = "02-top";
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--students") students = std::stoi(v);
        else if (a == "--seconds") seconds = std::stod(v);
        else if (a == "--rate") rate = std::stod(v);
        else if (a == "--lesson") lesson = v;
        else if (a == "--classes") classes = std::stoi(v);
        else if (a == "--sim-threads") sim_threads = v;
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    const auto tmp = hooke::test::scratch_dir("load_class");
    std::vector<std::string> args = {"--quiet", "--max-viewers", std::to_string(students + 10),
                                     "--max-classes", std::to_string(classes + 2), "--max-sessions", std::to_string(classes + 4),
                                     "--max-connections-per-address", std::to_string(classes * (students + 1) + 20),
                                     "--max-join-attempts-per-min", std::to_string(60 * (classes * (students + 1) + 20)),
                                     "--lessons-dir", std::string(HOOKE_SOURCE_DIR) + "/lessons"};
    if (!sim_threads.empty()) {
        args.push_back("--sim-threads");
        args.push_back(sim_threads);
    }
    hooke::test::ServerProcess srv(tmp / "data", args);
    const std::string key = json{{"teacher_key", hooke::test::test_teacher_key}}.dump();
    std::vector<std::unique_ptr<hooke::test::WsClient>> teachers;
    std::vector<std::string> codes;
    for (int k = 0; k < classes; ++k) {
        const std::string res = hooke::test::raw_http(srv.http_port, "POST /api/classes HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                                                 "Content-Type: application/json\r\nContent-Length: " +
                                                                     std::to_string(key.size()) + "\r\nConnection: close\r\n\r\n" + key);
        const json cls = json::parse(res.substr(res.find("\r\n\r\n") + 4));
        const std::string code = cls["code"], token = cls["token"];
        auto teacher = std::make_unique<hooke::test::WsClient>(srv.ws_port);
        teacher->event("hello");
        teacher->send({{"type", "host"}, {"class", code}, {"token", token}});
        teacher->event("class");
        teacher->send({{"type", "load"}, {"lesson", lesson}});
        if (teacher->event("loaded", 60).is_null()) {
            std::fprintf(stderr, "lesson %s did not load\n", lesson.c_str());
            return 1;
        }
        teacher->send({{"type", "subscribe"}, {"rate_hz", 0}});
        teachers.push_back(std::move(teacher));
        codes.push_back(code);
    }

    net::io_context ioc;
    std::vector<std::shared_ptr<Viewer>> viewers;
    for (int k = 0; k < classes; ++k) {
        const std::vector<std::string> opening = {json{{"type", "join"}, {"class", codes[std::size_t(k)]}}.dump(),
                                                  json{{"type", "subscribe"}, {"rate_hz", rate}}.dump()};
        for (int i = 0; i < students; ++i) {
            viewers.push_back(std::make_shared<Viewer>(ioc, srv.ws_port, opening));
            viewers.back()->start();
        }
    }
    students *= classes;
    for (int i = 0; i < 100; ++i) {
        run_for(ioc, 0.05);
        if (std::all_of(viewers.begin(), viewers.end(), [](auto& v) { return v->ready || v->failed; })) break;
    }
    for (auto& t : teachers) t->send({{"type", "play"}});
    run_for(ioc, 1.0);  // warm-up
    for (auto& v : viewers) v->measuring = true;
    const double cpu0 = cpu_seconds(srv.pid);
    const auto t0 = std::chrono::steady_clock::now();
    run_for(ioc, seconds);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto& v : viewers) v->measuring = false;
    const double cpu = cpu_seconds(srv.pid) - cpu0;

    const double expected = rate * wall;
    std::vector<double> all_latency, fractions;
    int good = 0, failed = 0;
    for (auto& v : viewers) {
        failed += v->failed ? 1 : 0;
        fractions.push_back(static_cast<double>(v->frames) / expected);
        good += static_cast<double>(v->frames) >= 0.99 * expected ? 1 : 0;
        all_latency.insert(all_latency.end(), v->latency.begin(), v->latency.end());
    }
    std::map<std::string, int> reasons;
    for (auto& v : viewers)
        if (v->failed) ++reasons[v->error];
    for (auto& [why, n] : reasons) std::printf("failed connections: %d x %s\n", n, why.c_str());
    std::printf("load_class: %d classes, %d students in all, lesson %s, %.0f Hz, %.1f s measured (--sim-threads %s)\n",
                classes, students, lesson.c_str(), rate, wall, sim_threads.empty() ? "cores" : sim_threads.c_str());
    std::printf("| metric | value |\n|---|---|\n");
    std::printf("| frames expected per student | %.0f |\n", expected);
    std::printf("| frames received per student: min / median / max | %.0f / %.0f / %.0f |\n",
                percentile(fractions, 0) * expected, percentile(fractions, 50) * expected,
                percentile(fractions, 100) * expected);
    std::printf("| students with >= 99 %% of frames | %d of %d |\n", good, students);
    std::printf("| failed connections | %d |\n", failed);
    std::printf("| latency p50 / p99 / max [ms] | %.2f / %.2f / %.2f |\n", percentile(all_latency, 50),
                percentile(all_latency, 99), percentile(all_latency, 100));
    std::printf("| server CPU [%% of one core] | %.1f |\n", 100.0 * cpu / wall);
    std::printf("| frames sent per second (all students) | %.0f |\n", static_cast<double>(all_latency.size()) / wall);
    const bool goal = good == students && percentile(all_latency, 99) < 50.0;
    std::printf("goal (all >= 99 %% of frames, p99 < 50 ms): %s\n", goal ? "met" : "NOT met");
    srv.stop();
    return 0;
}
