// Attack benchmark: what one victim session sees while an attacker does the heaviest allowed work.
// Starts hooke-server on free loopback ports. The victim plays lesson 02-top subscribed at 30 Hz and
// sends a ping every 50 ms; for each attack it reports the ping round trip (p50/p99/max) and the
// frames per second it received, plus /healthz round trips from a third client.
// usage: hooke_load_attack [--seconds 5]
#include <atomic>
#include <cstdio>
#include <functional>
#include <thread>

#include "load_common.hpp"
#include "support/server_process.hpp"
#include "support/server_util.hpp"
#include "support/ws_client.hpp"

using namespace hooke;
using namespace hooke::bench;
using nlohmann::json;
using clock_type = std::chrono::steady_clock;

namespace {

double since_ms(clock_type::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

struct VictimResult {
    std::vector<double> ping_ms, health_ms;
    int frames = 0;
    double seconds = 0;
};

/// The victim's measurement loop: ping, read until the pong (counting frames), pace to 50 ms.
VictimResult measure(hooke::test::WsClient& victim, int http_port, double seconds) {
    VictimResult r;
    std::atomic<bool> done{false};
    std::thread health([&] {
        while (!done) {
            const auto t0 = clock_type::now();
            const std::string res = hooke::test::raw_http(http_port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
            if (hooke::test::raw_status(res) == 200) r.health_ms.push_back(since_ms(t0));
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    });
    const auto start = clock_type::now();
    int i = 0;
    while (since_ms(start) < seconds * 1000) {
        const auto t0 = clock_type::now();
        victim.send({{"type", "ping"}, {"t", i++}});
        for (;;) {
            auto m = victim.read(10.0);
            if (!m) break;
            if (m->binary) {
                ++r.frames;
                continue;
            }
            if (json::parse(m->data)["type"] == "pong") break;
        }
        r.ping_ms.push_back(since_ms(t0));
        while (since_ms(t0) < 50) {
            auto m = victim.read(1.0);
            if (!m) break;
            if (m->binary) ++r.frames;
        }
    }
    r.seconds = since_ms(start) / 1000;
    done = true;
    health.join();
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    double seconds = 5;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--seconds") seconds = std::stod(v);
    }
    const auto tmp = hooke::test::scratch_dir("load_attack");
    hooke::test::ServerProcess srv(tmp / "data", {"--quiet", "--lessons-dir", std::string(HOOKE_SOURCE_DIR) + "/lessons"});
    CubeParams p;
    p.lattice = 10;  // 1331 particles; compact JSON just under the 1 MiB message limit
    const std::string big = scene_to_json_text(make_cube(p), -1);

    hooke::test::WsClient victim(srv.ws_port);
    victim.event("hello");
    victim.send({{"type", "load"}, {"lesson", "02-top"}, {"play", true}});
    victim.event("loaded", 20);
    victim.send({{"type", "subscribe"}, {"rate_hz", 30}});

    struct Attack {
        const char* name;
        std::function<void(std::atomic<bool>&)> run;
    };
    auto ws_attacker = [&](std::function<void(hooke::test::WsClient&)> once) {
        return [&, once](std::atomic<bool>& stop) {
            hooke::test::WsClient a(srv.ws_port);
            a.event("hello");
            a.send_text("{\"type\":\"load\",\"scene\":" + big + "}");
            a.event("loaded", 60);
            a.send({{"type", "subscribe"}, {"rate_hz", 0}});
            while (!stop) once(a);
        };
    };
    std::vector<Attack> attacks = {
        {"none (baseline)", [](std::atomic<bool>& stop) { while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(10)); }},
        {"step n=100000 on 1331 particles, repeated", ws_attacker([](hooke::test::WsClient& a) {
             // Keeps 100000 steps pending (the most a session may owe): the split step never ends.
             a.send({{"type", "step"}, {"n", 100000}});
             std::this_thread::sleep_for(std::chrono::milliseconds(500));
         })},
        {"advise, repeated (1331 particles)", ws_attacker([](hooke::test::WsClient& a) {
             a.send({{"type", "advise"}});
             a.event("advisor", 30);
         })},
        {"load of a 1 MiB scene, repeated", ws_attacker([&](hooke::test::WsClient& a) {
             a.send_text("{\"type\":\"load\",\"scene\":" + big + "}");
             a.event("loaded", 30);
         })},
        {"POST /api/runs, 4 clients in a loop", [&](std::atomic<bool>& stop) {
             const std::string body = json{{"lesson", "02-top"}, {"duration", 20}, {"every", 0.1}}.dump();
             std::vector<std::thread> ts;
             for (int k = 0; k < 4; ++k)
                 ts.emplace_back([&] {
                     while (!stop)
                         hooke::test::raw_http(srv.http_port, "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                                                          "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
                 });
             for (auto& t : ts) t.join();
         }},
        {"50 slow HTTP clients (half a request head each)", [&](std::atomic<bool>& stop) {
             std::vector<int> fds;
             for (int k = 0; k < 50; ++k) {
                 const int fd = socket(AF_INET, SOCK_STREAM, 0);
                 sockaddr_in addr{};
                 addr.sin_family = AF_INET;
                 addr.sin_port = htons(static_cast<std::uint16_t>(srv.http_port));
                 addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
                 if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
                     const char half[] = "GET /api/config HTTP/1.1\r\nHost: 1";
                     (void)!::send(fd, half, sizeof half - 1, MSG_NOSIGNAL);
                 }
                 fds.push_back(fd);
             }
             while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(10));
             for (int fd : fds) close(fd);
         }},
    };

    std::printf("load_attack: victim plays 02-top at 30 Hz and pings every 50 ms; %.0f s per attack\n\n", seconds);
    std::printf("| attack | victim ping p50 / p99 / max [ms] | victim frames/s (subscribed 30) | /healthz p50 / max [ms] |\n");
    std::printf("|---|---|---|---|\n");
    for (auto& a : attacks) {
        std::atomic<bool> stop{false};
        std::thread attacker([&] { a.run(stop); });
        measure(victim, srv.http_port, 1.5);  // the attack gets under way; the victim keeps reading
        VictimResult r = measure(victim, srv.http_port, seconds);
        stop = true;
        attacker.join();
        std::printf("| %s | %.2f / %.2f / %.2f | %.1f | %.2f / %.2f |\n", a.name, percentile(r.ping_ms, 50),
                    percentile(r.ping_ms, 99), percentile(r.ping_ms, 100), r.frames / r.seconds,
                    percentile(r.health_ms, 50), percentile(r.health_ms, 100));
        std::fflush(stdout);
    }
    srv.stop();
    return 0;
}
