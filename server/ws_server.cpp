// WebSocket transport with Boost.Beast 1.74 (header-only): handshake with Origin check, chunked
// reads so an oversized message is discarded and answered with an error instead of closing the
// connection, an ordered text queue (bounded in bytes) plus one newest-frame slot per connection,
// a per-address connection cap, and the session clock as an asio timer. The network and the hub
// run on one io thread (no locks); the hub sends expensive messages to its worker threads, whose
// results come back to this thread through net::post.
#include "ws_server.hpp"

#include <utility>  // Boost 1.74 asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <set>

#include "log.hpp"
#include "origin.hpp"

namespace hooke::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {
double steady_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
constexpr std::size_t read_chunk = 64 * 1024;         // bytes per read_some
constexpr std::size_t max_queued_events = 4096;       // a client this far behind on events is closed
constexpr double tick_seconds = 1.0 / 240.0;          // session clock period [s]
constexpr auto slow_close_grace = std::chrono::seconds(5);  // a non-reading client's close deadline
}  // namespace

class Connection;

struct WsServer::Impl {
    Impl(const Options& o, SessionHub& h, Metrics& m)
        : opt(o), hub(h), metrics(m), acceptor(ioc), timer(ioc), stop_timer(ioc), accept_timer(ioc) {
        hub.set_io_post([this](std::function<void()> f) { net::post(ioc, std::move(f)); });
    }
    void accept();
    void arm_tick();

    const Options& opt;
    SessionHub& hub;
    Metrics& metrics;
    // Declared before the io_context: its destructor destroys pending handlers, and with them
    // connections, whose destructors still use these.
    std::set<Connection*> connections;
    std::map<std::string, std::size_t> per_address;  ///< open connections per client address
    std::uint64_t next_id = 1;
    double accept_backoff_s = 0;   ///< grows while accept fails (fd limit), reset on success
    double last_accept_log_s = -1e9;
    bool stopping = false;
    std::chrono::steady_clock::time_point next_tick;
    net::io_context ioc{1};
    tcp::acceptor acceptor;
    net::steady_timer timer;
    net::steady_timer stop_timer;
    net::steady_timer accept_timer;
};

class Connection : public Client, public std::enable_shared_from_this<Connection> {
public:
    Connection(WsServer::Impl& server, tcp::socket socket) : srv_(server), ws_(std::move(socket)) {
        beast::error_code ec;
        // Frames are small and latency matters more than packet count: no Nagle delay.
        beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ec);
        const auto ep = beast::get_lowest_layer(ws_).socket().remote_endpoint(ec);
        address_ = ec ? "?" : ep.address().to_string();
        peer = ec ? "?" : address_ + ":" + std::to_string(ep.port());
        id = srv_.next_id++;
        srv_.connections.insert(this);
        ++srv_.per_address[address_];
    }
    ~Connection() override {
        srv_.connections.erase(this);
        if (auto it = srv_.per_address.find(address_); it != srv_.per_address.end() && --it->second == 0)
            srv_.per_address.erase(it);
        if (opened_) srv_.hub.on_close(*this);
    }

    /// Open connections from this connection's address, itself included.
    std::size_t from_same_address() const { return srv_.per_address[address_]; }

    void start() {
        beast::get_lowest_layer(ws_).expires_after(
            std::chrono::milliseconds(static_cast<long long>(srv_.opt.header_timeout_s * 1000)));
        http::async_read(beast::get_lowest_layer(ws_), hs_buffer_, request_,
                         [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
    }

    void send_text(std::string text) override {
        if (closing_ || failed_) return;
        if (texts_.size() >= max_queued_events ||
            (!texts_.empty() && queued_bytes_ + text.size() > srv_.opt.max_outbox_bytes)) {
            if (!srv_.opt.quiet) log_line("ws", peer + " #" + std::to_string(id) + " too slow reading events; closing");
            ++srv_.metrics.refused;
            texts_.clear();
            queued_bytes_ = 0;
            pending_frame_.reset();
            close_after_send("client too slow");
            // It may not read the close frame either: the socket goes after a grace period.
            close_timer_.expires_after(slow_close_grace);
            close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
                if (ec) return;
                beast::error_code ignored;
                beast::get_lowest_layer(self->ws_).socket().close(ignored);
            });
            return;
        }
        queued_bytes_ += text.size();
        texts_.push_back(std::move(text));
        pump();
    }

    void send_frame(std::shared_ptr<const std::vector<std::uint8_t>> frame) override {
        if (closing_ || failed_) return;
        if (pending_frame_) ++srv_.metrics.frames_dropped;  // newest frame only
        pending_frame_ = std::move(frame);
        pump();
    }

    void close_after_send(std::string_view reason) override {
        if (closing_ || failed_) return;
        closing_ = true;
        close_reason_ = std::string(reason);
        pump();
    }

private:
    void on_request(beast::error_code ec) {
        if (ec) return;  // not a complete HTTP request: drop the socket
        const std::string target(request_.target());
        const bool path_ok = target == "/ws" || target.rfind("/ws?", 0) == 0 || target == "/";
        const std::string origin(request_[http::field::origin]);
        const std::string host(request_[http::field::host]);
        if (!websocket::is_upgrade(request_) || !path_ok)
            return refuse(http::status::not_found, "WebSocket sessions are served at /ws");
        if (!host_allowed(host, srv_.opt.server_names, srv_.opt.allow_origins)) {
            if (!srv_.opt.quiet) log_line("ws", peer + " refused host " + host.substr(0, 80));
            ++srv_.metrics.refused;
            return refuse(http::status::forbidden, "host not served here (add it with --server-name)");
        }
        if (!origin_allowed(origin, host, srv_.opt.allow_origins)) {
            log_line("ws", peer + " refused origin " + origin);
            return refuse(http::status::forbidden, "origin not allowed");
        }
        beast::get_lowest_layer(ws_).expires_never();
        ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
        ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
            res.set(http::field::server, "hooke-server/" HOOKE_VERSION);
        }));
        // Beyond this the connection is closed with 1009; below it, messages over the limit are
        // read in chunks, discarded and answered with a "too_large" error.
        ws_.read_message_max(std::max<std::size_t>(64u << 20, 4 * srv_.opt.max_message_bytes));
        ws_.auto_fragment(false);
        ws_.async_accept(request_, [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
    }

public:
    /// Over the per-address cap: one short JSON 429 without reading the request, then close.
    void refuse_busy() {
        static const std::string body = "{\"error\":{\"code\":\"limit\",\"message\":\"too many connections from this address\"}}";
        auto text = std::make_shared<std::string>("HTTP/1.1 429 Too Many Requests\r\nContent-Type: application/json\r\n"
                                                  "Connection: close\r\nContent-Length: " + std::to_string(body.size()) +
                                                  "\r\n\r\n" + body);
        beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(2));
        net::async_write(beast::get_lowest_layer(ws_), net::buffer(*text),
                         [self = shared_from_this(), text](beast::error_code, std::size_t) {
                             beast::error_code ignored;
                             beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
                             beast::get_lowest_layer(self->ws_).socket().close(ignored);
                         });
    }

private:
    void refuse(http::status status, const std::string& why) {
        auto res = std::make_shared<http::response<http::string_body>>(status, request_.version());
        res->set(http::field::content_type, "application/json");
        res->body() = std::string("{\"error\":{\"code\":\"refused\",\"message\":\"") + why + "\"}}";
        res->keep_alive(false);
        res->prepare_payload();
        http::async_write(beast::get_lowest_layer(ws_), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
            beast::error_code ignored;
            beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
        });
    }

    void on_accept(beast::error_code ec) {
        if (ec) return;
        opened_ = true;
        if (!srv_.hub.on_open(*this, steady_seconds())) {
            close_after_send("session limit");
            return;
        }
        read();
    }

    void read() {
        ws_.async_read_some(read_buffer_, read_chunk,
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->on_read(ec, n); });
    }

    void on_read(beast::error_code ec, std::size_t) {
        if (ec) return fail(ec, "read");
        const std::size_t n = read_buffer_.size();
        message_bytes_ += n;
        if (!oversized_ && message_.size() + n <= srv_.opt.max_message_bytes) {
            const auto data = read_buffer_.data();
            message_.append(static_cast<const char*>(data.data()), data.size());
        } else {
            oversized_ = true;
            message_.clear();
            message_.shrink_to_fit();
        }
        read_buffer_.consume(n);
        if (ws_.is_message_done()) {
            const double now = steady_seconds();
            if (ws_.got_binary()) srv_.hub.on_rejected(*this, message_bytes_, true, now);
            else if (oversized_) srv_.hub.on_rejected(*this, message_bytes_, false, now);
            else srv_.hub.on_message(*this, message_, now);
            message_.clear();
            message_bytes_ = 0;
            oversized_ = false;
        }
        if (!failed_) read();
    }

    void pump() {
        if (writing_ || failed_) return;
        if (!texts_.empty()) {
            current_text_ = std::move(texts_.front());
            texts_.pop_front();
            queued_bytes_ -= current_text_.size();
            writing_ = true;
            ws_.text(true);
            ws_.async_write(net::buffer(current_text_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec, false); });
        } else if (pending_frame_ && !closing_) {
            current_frame_ = std::move(pending_frame_);
            pending_frame_.reset();
            writing_ = true;
            ws_.binary(true);
            ws_.async_write(net::buffer(*current_frame_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec, true); });
        } else if (closing_ && !close_sent_) {
            close_sent_ = true;
            writing_ = true;
            websocket::close_reason cr(srv_.stopping ? websocket::close_code::going_away : websocket::close_code::policy_error,
                                       close_reason_.substr(0, 120));
            ws_.async_close(cr, [self = shared_from_this()](beast::error_code) { self->writing_ = false; });
        }
    }

    void on_write(beast::error_code ec, bool frame) {
        writing_ = false;
        if (ec) return fail(ec, "write");
        if (frame) {
            ++srv_.metrics.frames_sent;
            current_frame_.reset();
        }
        pump();
    }

    void fail(beast::error_code ec, const char* what) {
        if (failed_) return;
        failed_ = true;
        if (ec != websocket::error::closed && ec != net::error::operation_aborted && ec != net::error::eof &&
            !srv_.opt.quiet)
            log_line("ws", peer + " #" + std::to_string(id) + " " + what + " error: " + ec.message());
        beast::error_code ignored;
        beast::get_lowest_layer(ws_).socket().close(ignored);
    }

    WsServer::Impl& srv_;
    websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer hs_buffer_;
    http::request<http::string_body> request_;
    beast::flat_buffer read_buffer_;
    std::string message_;
    std::size_t message_bytes_ = 0;
    bool oversized_ = false;
    std::deque<std::string> texts_;
    std::size_t queued_bytes_ = 0;  ///< bytes in texts_
    std::string current_text_;
    std::string address_;
    net::steady_timer close_timer_{ws_.get_executor()};
    std::shared_ptr<const std::vector<std::uint8_t>> pending_frame_, current_frame_;
    bool writing_ = false, closing_ = false, close_sent_ = false, failed_ = false, opened_ = false;
    std::string close_reason_;
};

void WsServer::Impl::accept() {
    acceptor.async_accept(ioc, [this](beast::error_code ec, tcp::socket socket) {
        if (stopping) return;
        if (ec) {
            // Out of file descriptors (or similar): wait before trying again, doubling up to 1 s,
            // and log at most once per 10 s so the log cannot flood.
            accept_backoff_s = std::clamp(accept_backoff_s * 2, 0.01, 1.0);
            const double now = steady_seconds();
            if (!opt.quiet && now - last_accept_log_s >= 10) {
                last_accept_log_s = now;
                log_line("ws", "accept error: " + ec.message() + " (backing off)");
            }
            accept_timer.expires_after(std::chrono::milliseconds(static_cast<long long>(accept_backoff_s * 1000)));
            accept_timer.async_wait([this](beast::error_code e) {
                if (!e && !stopping) accept();
            });
            return;
        }
        accept_backoff_s = 0;
        auto c = std::make_shared<Connection>(*this, std::move(socket));
        if (c->from_same_address() > opt.max_connections_per_address) {
            ++metrics.refused;
            c->refuse_busy();
        } else {
            c->start();
        }
        accept();
    });
}

void WsServer::Impl::arm_tick() {
    next_tick += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(tick_seconds));
    const auto now = std::chrono::steady_clock::now();
    if (next_tick < now) next_tick = now;  // fell behind: do not burst
    timer.expires_at(next_tick);
    timer.async_wait([this](beast::error_code ec) {
        if (ec || stopping) return;
        hub.tick(steady_seconds(), 0.7 * tick_seconds);  // leave 30 % of each tick to the network
        arm_tick();
    });
}

WsServer::WsServer(const Options& options, SessionHub& hub, Metrics& metrics)
    : impl_(std::make_unique<Impl>(options, hub, metrics)) {}

WsServer::~WsServer() = default;

int WsServer::bind() {
    Impl& s = *impl_;
    beast::error_code ec;
    const auto address = net::ip::make_address(s.opt.host, ec);
    if (ec) throw std::runtime_error("--host: not an IP address: " + s.opt.host);
    const tcp::endpoint ep(address, static_cast<unsigned short>(s.opt.ws_port));
    s.acceptor.open(ep.protocol(), ec);
    if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) s.acceptor.bind(ep, ec);
    if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("cannot listen for WebSocket on " + s.opt.host + ":" + std::to_string(s.opt.ws_port) + ": " + ec.message());
    return s.acceptor.local_endpoint().port();
}

void WsServer::serve() {
    Impl& s = *impl_;
    s.accept();
    s.next_tick = std::chrono::steady_clock::now();
    s.arm_tick();
    s.ioc.run();
    s.hub.stop_workers();
}

void WsServer::stop() {
    Impl& s = *impl_;
    net::post(s.ioc, [&s] {
        if (s.stopping) return;
        s.stopping = true;
        beast::error_code ignored;
        s.acceptor.close(ignored);
        s.timer.cancel();
        s.accept_timer.cancel();
        s.hub.shutdown("server shutting down");
        // Connections without a session (not known to the hub) get their close frame too.
        for (Connection* c : s.connections) c->close_after_send("server shutting down");
        // Give close frames a moment, then stop the loop.
        s.stop_timer.expires_after(std::chrono::milliseconds(300));
        s.stop_timer.async_wait([&s](beast::error_code) { s.ioc.stop(); });
    });
}

}  // namespace hooke::server
