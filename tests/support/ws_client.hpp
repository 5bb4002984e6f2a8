#pragma once
/// A small WebSocket client on Boost.Beast for tests and the load benchmark: connect to
/// 127.0.0.1, send JSON, receive events and binary frames with a timeout.
#include <utility>  // Boost 1.74 asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "time_scale.hpp"

namespace hooke::test {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;

struct WsMessage {
    bool binary = false;
    std::string data;
};

class WsClient {
public:
    /// Connect and handshake on /ws; `origin` empty sends no Origin header. Throws on failure.
    /// `host` empty sends "127.0.0.1:port" as the Host header.
    explicit WsClient(int port, const std::string& origin = "", const std::string& target = "/ws",
                      const std::string& host = "") {
        net::ip::tcp::endpoint ep(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port));
        ws_.next_layer().connect(ep);
        ws_.next_layer().set_option(net::ip::tcp::no_delay(true));
        if (!origin.empty())
            ws_.set_option(websocket::stream_base::decorator(
                [origin](websocket::request_type& req) { req.set(beast::http::field::origin, origin); }));
        ws_.read_message_max(256u << 20);
        ws_.handshake(host.empty() ? "127.0.0.1:" + std::to_string(port) : host, target);
    }

    void send(const nlohmann::json& msg) { send_text(msg.dump()); }
    void send_text(const std::string& text) {
        ws_.text(true);
        ws_.write(net::buffer(text));
    }
    void send_binary(const std::string& bytes) {
        ws_.binary(true);
        ws_.write(net::buffer(bytes));
    }

    /// The next message, or nullopt after `timeout_s` (the connection is then unusable) or on close.
    std::optional<WsMessage> read(double timeout_s = default_wait_s()) {
        if (dead_) return std::nullopt;
        beast::flat_buffer buf;
        bool done = false;
        beast::error_code err;
        ws_.async_read(buf, [&](beast::error_code ec, std::size_t) {
            done = true;
            err = ec;
        });
        ioc_.restart();
        ioc_.run_for(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(timeout_s)));
        if (!done) {
            dead_ = true;
            beast::error_code ignored;
            ws_.next_layer().cancel(ignored);
            ioc_.restart();
            ioc_.run();
            return std::nullopt;
        }
        if (err) {
            dead_ = true;
            close_reason = ws_.reason().reason.c_str();
            return std::nullopt;
        }
        WsMessage m;
        m.binary = ws_.got_binary();
        m.data = beast::buffers_to_string(buf.data());
        return m;
    }

    /// Next JSON event of this type (frames and other events are skipped). Null on timeout.
    nlohmann::json event(const std::string& type, double timeout_s = default_wait_s()) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
        while (std::chrono::steady_clock::now() < end) {
            auto m = read(std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count());
            if (!m) return nullptr;
            if (m->binary) continue;
            auto e = nlohmann::json::parse(m->data);
            events.push_back(e);
            if (e["type"] == type) return e;
        }
        return nullptr;
    }

    /// Next binary frame, decoded (events in between are kept in `events`).
    std::optional<FrameView> frame(double timeout_s = default_wait_s()) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
        while (std::chrono::steady_clock::now() < end) {
            auto m = read(std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count());
            if (!m) return std::nullopt;
            if (!m->binary) {
                events.push_back(nlohmann::json::parse(m->data));
                continue;
            }
            return decode_frame(reinterpret_cast<const std::uint8_t*>(m->data.data()), m->data.size());
        }
        return std::nullopt;
    }

    void close() {
        beast::error_code ignored;
        ws_.close(websocket::close_code::normal, ignored);
    }

    std::vector<nlohmann::json> events;  ///< every event seen while waiting for something else
    std::string close_reason;

private:
    net::io_context ioc_;
    websocket::stream<net::ip::tcp::socket> ws_{ioc_};
    bool dead_ = false;
};

/// Host class `code` on `teacher`'s fresh connection: read its hello, send `host` with the teacher
/// `token`, and return the `class` event (null when none came).
inline nlohmann::json host_class(WsClient& teacher, const std::string& code, const std::string& token) {
    teacher.event("hello");
    teacher.send({{"type", "host"}, {"class", code}, {"token", token}});
    return teacher.event("class");
}

}  // namespace hooke::test
