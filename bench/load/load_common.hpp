#pragma once
/// Shared pieces of the load benchmarks: an asynchronous Beast viewer that records frame
/// latencies from the header's send time, the server's CPU time from /proc, percentiles.
#include <utility>  // Boost 1.74 asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"

namespace hooke::bench {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;

inline double epoch_ms() {
    using namespace std::chrono;
    return duration<double, std::milli>(system_clock::now().time_since_epoch()).count();
}

/// User + system CPU seconds of a process (/proc/PID/stat fields 14 and 15).
inline double cpu_seconds(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = stat.rfind(')');
    if (close == std::string::npos) return 0;
    std::istringstream rest(stat.substr(close + 2));
    std::string field;
    double ut = 0, st = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
        if (i == 14) ut = std::stod(field);
        if (i == 15) st = std::stod(field);
    }
    return (ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

/// CPU time of all the machine's cores, busy and idle [s] (/proc/stat's first line), to state what
/// share of the machine a measurement had: the server, this client, and everything else.
struct MachineCpu {
    double busy = 0, idle = 0;
};
inline MachineCpu machine_cpu() {
    std::ifstream in("/proc/stat");
    std::string cpu;
    double user = 0, nice = 0, sys = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
    in >> cpu >> user >> nice >> sys >> idle >> iowait >> irq >> softirq >> steal;
    const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
    return {(user + nice + sys + irq + softirq + steal) / tick, (idle + iowait) / tick};
}

inline double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size())));
    return v[i];
}

/// One WebSocket client on a shared io_context: connects, sends its opening messages in order,
/// then reads forever, recording frames received inside the measurement window.
class Viewer : public std::enable_shared_from_this<Viewer> {
public:
    Viewer(net::io_context& ioc, int port, std::vector<std::string> opening)
        : ws_(ioc), port_(port), opening_(std::move(opening)) {}

    void start() {
        net::ip::tcp::endpoint ep(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_));
        beast::get_lowest_layer(ws_).async_connect(ep, [self = shared_from_this()](beast::error_code ec) {
            if (ec) return self->fail(ec, "connect");
            beast::get_lowest_layer(self->ws_).socket().set_option(net::ip::tcp::no_delay(true));
            self->ws_.read_message_max(64u << 20);
            self->ws_.async_handshake("127.0.0.1:" + std::to_string(self->port_), "/ws",
                                      [self](beast::error_code e) {
                                          if (e) return self->fail(e, "handshake");
                                          self->read();
                                          self->write_next();
                                      });
        });
    }

    bool measuring = false;        ///< record frames now
    std::uint64_t frames = 0;      ///< frames received while measuring
    std::vector<double> latency;   ///< receive time - header send time [ms], while measuring
    std::uint64_t first_steps = 0, last_steps = 0;  ///< diagnostics "steps" of the first/last measured frame
    double first_t_ms = 0, last_t_ms = 0;           ///< receive times of those frames [ms]
    bool failed = false;
    std::string error;             ///< first failure, e.g. "read: end of stream"
    bool ready = false;            ///< every opening message written
    std::uint64_t errors = 0;      ///< "error" events received

private:
    void fail(const beast::error_code& ec, const char* where) {
        if (!failed) error = std::string(where) + ": " + ec.message();
        failed = true;
    }
    void write_next() {
        if (next_ >= opening_.size()) {
            ready = true;
            return;
        }
        ws_.text(true);
        ws_.async_write(net::buffer(opening_[next_]), [self = shared_from_this()](beast::error_code ec, std::size_t) {
            if (ec) return self->fail(ec, "write");
            ++self->next_;
            self->write_next();
        });
    }
    void read() {
        ws_.async_read(buf_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
            if (ec) return self->fail(ec, "read");
            self->on_message();
            self->buf_.consume(self->buf_.size());
            self->read();
        });
    }
    void on_message() {
        const double now = epoch_ms();
        const auto data = buf_.data();
        if (!ws_.got_binary()) {
            const std::string text(static_cast<const char*>(data.data()), data.size());
            if (text.find("\"type\":\"error\"") != std::string::npos) ++errors;
            return;
        }
        if (!measuring) return;
        auto f = decode_frame(static_cast<const std::uint8_t*>(data.data()), data.size());
        if (!f) return;
        ++frames;
        latency.push_back(now - f->send_ms);
        const auto steps = static_cast<std::uint64_t>(f->diagnostics[22]);
        if (frames == 1) {
            first_steps = steps;
            first_t_ms = now;
        }
        last_steps = steps;
        last_t_ms = now;
    }

    websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer buf_;
    int port_;
    std::vector<std::string> opening_;
    std::size_t next_ = 0;
};

/// Run `ioc` on this thread for `seconds`.
inline void run_for(net::io_context& ioc, double seconds) {
    ioc.restart();
    ioc.run_for(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(seconds)));
}

}  // namespace hooke::bench
