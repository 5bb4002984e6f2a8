// Load benchmark: N independent sessions of the top on one server, each playing.
// Reports sustained steps per second of each session, measured from the "steps" diagnostic in
// the frames it receives, at real time (rate 1: 1/dt steps/s, 8000 for the top at dt = 1.25e-4) and
// saturated (rate 100: as fast as the server can go, the io thread shared by all sessions).
// Saturated runs are repeated for each --sim-threads count given (e.g. 1,2): the ratio of their
// total steps/s is the stepping speed-up of the sim threads.
// With --find-max, it then searches for the most sessions that all keep real time (each within
// 2 % of 1/dt steps/s, dt from the lesson's scene.json: integrator.dt): doubling from --sessions, then bisecting,
// at most --max-tries servers in all.
// usage: hooke_load_sessions [--sessions 50] [--seconds 10] [--lesson 02-top] [--sim-threads 1,2]
//                            [--find-max] [--max-tries 8]
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "load_common.hpp"
#include "support/server_process.hpp"

using namespace hooke;
using namespace hooke::bench;
using nlohmann::json;

namespace {
struct Measured {
    double total = 0, min = 0;
    int failed = 0, measured = 0;
};

Measured measure(int port, pid_t pid, int sessions, double seconds, double rate, const std::string& lesson,
               const std::string& threads) {
    net::io_context ioc;
    std::vector<std::shared_ptr<Viewer>> clients;
    const std::vector<std::string> opening = {json{{"type", "load"}, {"lesson", lesson}}.dump(),
                                              json{{"type", "set_rate"}, {"rate", rate}}.dump(),
                                              json{{"type", "subscribe"}, {"rate_hz", 10}}.dump(),
                                              json{{"type", "play"}}.dump()};
    for (int i = 0; i < sessions; ++i) {
        clients.push_back(std::make_shared<Viewer>(ioc, port, opening));
        clients.back()->start();
    }
    run_for(ioc, 2.0);  // connect, load, warm up
    for (auto& c : clients) c->measuring = true;
    const double cpu0 = cpu_seconds(pid), self0 = cpu_seconds(getpid());
    const MachineCpu m0 = machine_cpu();
    const auto t0 = std::chrono::steady_clock::now();
    run_for(ioc, seconds);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds(pid) - cpu0, self = cpu_seconds(getpid()) - self0;
    const MachineCpu m1 = machine_cpu();
    const double idle = m1.idle - m0.idle, all = idle + m1.busy - m0.busy;
    std::vector<double> rates;
    int failed = 0;
    for (auto& c : clients) {
        failed += (c->failed || c->errors > 0) ? 1 : 0;
        const double dt_s = (c->last_t_ms - c->first_t_ms) * 1e-3;
        if (c->frames >= 2 && dt_s > 0) rates.push_back(static_cast<double>(c->last_steps - c->first_steps) / dt_s);
    }
    double total = 0;
    for (double r : rates) total += r;
    std::printf("| %.0f | %s | %d | %zu | %.0f / %.0f / %.0f | %.0f | %.1f | %.1f | %.0f | %d |\n", rate, threads.c_str(), sessions,
                rates.size(), percentile(rates, 0), percentile(rates, 50), percentile(rates, 100), total,
                100.0 * cpu / wall, 100.0 * self / wall, all > 0 ? 100.0 * idle / all : 0.0, failed);
    std::fflush(stdout);
    return {total, percentile(rates, 0), failed, static_cast<int>(rates.size())};
}

Measured run_server(int sessions, double seconds, double rate, const std::string& lesson, const std::string& n) {
    const auto tmp = hooke::test::scratch_dir("load_sessions");
    std::vector<std::string> args = {"--quiet", "--max-sessions", std::to_string(sessions + 4),
                                     "--max-connections-per-address", std::to_string(sessions + 20),
                                     "--lessons-dir", std::string(HOOKE_SOURCE_DIR) + "/lessons"};
    if (!n.empty()) {
        args.push_back("--sim-threads");
        args.push_back(n);
    }
    hooke::test::ServerProcess srv(tmp / "data", args);
    const Measured m = measure(srv.ws_port, srv.pid, sessions, seconds, rate, lesson, n.empty() ? "cores" : n);
    srv.stop();
    return m;
}

/// The lesson's time step [s] (its scene.json), 0 when it names none.
double lesson_dt(const std::string& lesson) {
    std::ifstream f(std::string(HOOKE_SOURCE_DIR) + "/lessons/" + lesson + "/scene.json");
    std::stringstream text;
    text << f.rdbuf();
    try {
        const json scene = json::parse(text.str());
        const auto integ = scene.find("integrator");  // the step lives in integrator.dt (docs/scene-format.md)
        return integ != scene.end() && integ->is_object() ? integ->value("dt", 0.0) : 0.0;
    } catch (const std::exception&) {
        return 0;
    }
}
}  // namespace

int main(int argc, char** argv) {
    int sessions = 50;
    double seconds = 10;
    std::string lesson = "02-top", sim_threads;
    bool find_max = false;
    int max_tries = 8;
    for (int i = 1; i < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--find-max") {
            find_max = true;
            --i;
            continue;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr, "%s needs a value\n", a.c_str());
            return 2;
        }
        const std::string v = argv[i + 1];
        if (a == "--sessions") sessions = std::stoi(v);
        else if (a == "--max-tries") max_tries = std::stoi(v);
        else if (a == "--seconds") seconds = std::stod(v);
        else if (a == "--lesson") lesson = v;
        else if (a == "--sim-threads") sim_threads = v;
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    std::printf("load_sessions: %d independent sessions of %s, %.0f s each measurement\n", sessions, lesson.c_str(), seconds);
    std::printf("| rate | sim threads | sessions | measured | steps/s per session min / median / max | total steps/s | server CPU [%% core] | client CPU [%% core] | machine idle [%%] | failed |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<std::string> counts;
    for (std::size_t p = 0; !sim_threads.empty() && p != std::string::npos;) {
        const std::size_t q = sim_threads.find(',', p);
        counts.push_back(sim_threads.substr(p, q == std::string::npos ? q : q - p));
        p = q == std::string::npos ? q : q + 1;
    }
    if (counts.empty()) counts.push_back("");
    std::vector<double> saturated;
    for (double rate : {1.0, 100.0})
        for (const std::string& n : counts) {
            if (rate == 1.0 && n != counts.back()) continue;  // real time: the last count only
            const Measured m = run_server(sessions, seconds, rate, lesson, n);
            if (rate == 100.0) saturated.push_back(m.total);
        }
    for (std::size_t i = 1; i < saturated.size(); ++i)
        std::printf("saturated total steps/s, %s threads vs %s: %.2fx\n", counts[i].c_str(), counts[0].c_str(),
                    saturated[i] / saturated[0]);
    if (!find_max) return 0;
    const double dt = lesson_dt(lesson);
    if (!(dt > 0)) {
        std::fprintf(stderr, "lesson %s names no dt in its scene.json: no real-time target\n", lesson.c_str());
        return 1;
    }
    const double target = 1.0 / dt;
    std::printf("\nreal time search (%s threads): every session >= 98 %% of %.0f steps/s\n",
                counts.back().empty() ? "cores" : counts.back().c_str(), target);
    std::printf("| rate | sim threads | sessions | measured | steps/s per session min / median / max | total steps/s | server CPU [%% core] | client CPU [%% core] | machine idle [%%] | failed |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    auto keeps = [&](int n) {
        const Measured m = run_server(n, seconds, 1.0, lesson, counts.back());
        return m.failed == 0 && m.measured == n && m.min >= 0.98 * target;
    };
    int good = 0, bad = 0, tries = 0;
    for (int n = sessions; tries < max_tries && n <= 2000; n *= 2) {
        ++tries;
        if (keeps(n)) good = n;
        else {
            bad = n;
            break;
        }
    }
    while (bad > 0 && bad - good > std::max(2, good / 10) && tries < max_tries) {
        const int mid = (good + bad) / 2;
        ++tries;
        (keeps(mid) ? good : bad) = mid;
    }
    if (bad == 0) std::printf("sessions in real time: at least %d (the search stopped there)\n", good);
    else std::printf("sessions in real time: %d (%d did not keep it)\n", good, bad);
    return 0;
}
