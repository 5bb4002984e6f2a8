// The public HTTP front (see http_front.hpp): asio on one thread, a deadline per connection.
#include "http_front.hpp"

#include <utility>  // Boost 1.74 asio uses std::exchange without including it (C++20)

#include <boost/asio.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "http_head.hpp"
#include "log.hpp"

namespace hooke::server {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using error_code = boost::system::error_code;

namespace {
constexpr std::size_t max_head_bytes = 16 * 1024;
constexpr auto relay_idle = std::chrono::seconds(300);  // upstream silent or client not reading
constexpr auto refusal_grace = std::chrono::seconds(5);

double steady_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::chrono::steady_clock::duration seconds(double s) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}
const char* reason_of(int status) {
    switch (status) {
        case 200: return "OK";
        case 400: return "Bad Request";
        case 408: return "Request Timeout";
        case 413: return "Payload Too Large";
        case 415: return "Unsupported Media Type";
        case 416: return "Range Not Satisfiable";
        case 429: return "Too Many Requests";
        case 431: return "Request Header Fields Too Large";
        case 502: return "Bad Gateway";
        default: return "Error";
    }
}
std::string json_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue;
        out += c;
    }
    return out;
}
}  // namespace

struct HttpFront::Impl {
    Impl(const Options& o, Metrics& m) : opt(o), metrics(m) {}
    void accept();

    const Options& opt;
    Metrics& metrics;
    std::map<std::string, std::size_t> per_address;
    int upstream_port = 0;
    bool stopping = false;
    double backoff_s = 0, last_accept_log_s = -1e9;
    net::io_context ioc{1};
    tcp::acceptor acceptor{ioc};
    net::steady_timer accept_timer{ioc};
};

namespace {

class FrontConnection : public std::enable_shared_from_this<FrontConnection> {
public:
    FrontConnection(HttpFront::Impl& srv, tcp::socket socket)
        : srv_(srv), client_(std::move(socket)), upstream_(srv.ioc), deadline_(srv.ioc) {
        error_code ec;
        const auto ep = client_.remote_endpoint(ec);
        address_ = ec ? "?" : ep.address().to_string();
        ++srv_.per_address[address_];
    }
    ~FrontConnection() {
        if (auto it = srv_.per_address.find(address_); it != srv_.per_address.end() && --it->second == 0)
            srv_.per_address.erase(it);
    }

    void start() {
        if (srv_.per_address[address_] > srv_.opt.max_connections_per_address)
            return respond(429, "limit", "too many connections from this address");
        arm(seconds(srv_.opt.header_timeout_s));
        net::async_read_until(client_, net::dynamic_buffer(in_, max_head_bytes), "\r\n\r\n",
                              [self = shared_from_this()](error_code ec, std::size_t n) { self->on_head(ec, n); });
    }

private:
    enum class Phase { head, body, relay, closing };

    void arm(std::chrono::steady_clock::duration d) {
        deadline_.expires_after(d);
        deadline_.async_wait([self = shared_from_this(), gen = ++timer_gen_](error_code ec) {
            if (ec || gen != self->timer_gen_) return;
            self->on_deadline();
        });
    }

    void on_deadline() {
        error_code ignored;
        client_.cancel(ignored);  // the pending read ends (aborted) before the answer's linger read starts
        if (phase_ == Phase::head || phase_ == Phase::body)
            return respond(408, "timeout", phase_ == Phase::head ? "the request head took too long to arrive"
                                                                 : "the request body took too long to arrive");
        close_all();
    }

    void on_head(error_code ec, std::size_t n) {
        if (phase_ != Phase::head) return;
        if (ec == net::error::not_found) return respond(431, "too_large", "request head larger than 16384 bytes");
        if (ec) return close_all();
        head_end_ = n;
        if (!parse_head()) return;  // answered
        phase_ = Phase::body;
        arm(seconds(srv_.opt.request_timeout_s));
        read_body();
    }

    /// Checks the head; keeps the one forwarded upstream. Returns false after answering.
    bool parse_head() {
        HeadCheck h = check_request_head(std::string_view(in_).substr(0, head_end_ - 4), srv_.opt.max_message_bytes,
                                         address_, peer_header);
        if (h.status != 0) return respond(h.status, h.code, h.message), false;
        if (h.healthz) {
            ++srv_.metrics.http_requests;
            return respond(200, "", ""), false;
        }
        chunked_ = h.chunked;
        body_length_ = h.body_length;
        out_ = std::move(h.forwarded);
        return true;
    }

    std::size_t body_have() const { return in_.size() - head_end_; }

    bool body_complete() const {
        if (chunked_) {
            const std::string_view b(in_.data() + head_end_, body_have());
            return b.rfind("0\r\n\r\n", 0) == 0 || (b.size() >= 7 && b.substr(b.size() - 7) == "\r\n0\r\n\r\n");
        }
        return body_have() >= body_length_;
    }

    void read_body() {
        if (body_complete()) return connect_upstream();
        if (chunked_ && body_have() > srv_.opt.max_message_bytes + 64 * 1024)
            return respond(413, "too_large", "chunked body exceeds the limit of " +
                                                 std::to_string(srv_.opt.max_message_bytes) + " bytes");
        const std::size_t want = chunked_ ? sizeof chunk_ : std::min(sizeof chunk_, body_length_ - body_have());
        client_.async_read_some(net::buffer(chunk_, want), [self = shared_from_this()](error_code ec, std::size_t n) {
            if (self->phase_ != Phase::body) return;
            if (ec) return self->close_all();
            self->in_.append(self->chunk_, n);
            self->read_body();
        });
    }

    void connect_upstream() {
        phase_ = Phase::relay;
        out_.append(in_, head_end_, chunked_ ? std::string::npos : body_length_);
        in_.clear();
        in_.shrink_to_fit();
        arm(relay_idle);
        const tcp::endpoint ep(net::ip::address_v4::loopback(), static_cast<unsigned short>(srv_.upstream_port));
        upstream_.async_connect(ep, [self = shared_from_this()](error_code ec) {
            if (ec) {
                self->phase_ = Phase::head;  // nothing sent yet: the client gets an answer
                return self->respond(502, "unavailable", "the API is not reachable");
            }
            net::async_write(self->upstream_, net::buffer(self->out_), [self](error_code e, std::size_t) {
                if (e) return self->close_all();
                self->out_.clear();
                self->out_.shrink_to_fit();
                self->relay();
            });
        });
    }

    void relay() {
        upstream_.async_read_some(net::buffer(chunk_), [self = shared_from_this()](error_code ec, std::size_t n) {
            if (ec) {
                error_code ignored;
                self->client_.shutdown(tcp::socket::shutdown_send, ignored);
                return self->close_all();
            }
            self->arm(relay_idle);
            net::async_write(self->client_, net::buffer(self->chunk_, n), [self](error_code e, std::size_t) {
                if (e) return self->close_all();
                self->arm(relay_idle);
                self->relay();
            });
        });
    }

    void respond(int status, const std::string& code, const std::string& message) {
        phase_ = Phase::closing;
        if (status >= 400) {
            ++srv_.metrics.refused;
            if (!srv_.opt.quiet) log_line("http", address_ + " refused " + std::to_string(status) + " " + message);
        }
        const std::string body = status == 200 ? std::string("{\"status\":\"ok\"}")
                                               : "{\"error\":{\"code\":\"" + code + "\",\"message\":\"" +
                                                     json_escape(message) + "\"}}";
        out_ = "HTTP/1.1 " + std::to_string(status) + " " + reason_of(status) +
               "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " + std::to_string(body.size()) +
               "\r\n\r\n" + body;
        arm(refusal_grace);
        net::async_write(client_, net::buffer(out_), [self = shared_from_this()](error_code, std::size_t) {
            error_code ignored;
            self->client_.shutdown(tcp::socket::shutdown_send, ignored);
            self->linger();
        });
    }

    /// After an answer: read (and drop) what the client still sends until it closes or the grace
    /// period ends, so the answer is not lost to a reset.
    void linger() {
        client_.async_read_some(net::buffer(chunk_), [self = shared_from_this()](error_code ec, std::size_t) {
            if (ec) return self->close_all();
            self->linger();
        });
    }

    void close_all() {
        phase_ = Phase::closing;
        ++timer_gen_;
        deadline_.cancel();
        error_code ignored;
        client_.close(ignored);
        upstream_.close(ignored);
    }

    HttpFront::Impl& srv_;
    tcp::socket client_, upstream_;
    net::steady_timer deadline_;
    std::uint64_t timer_gen_ = 0;
    std::string address_;
    Phase phase_ = Phase::head;
    std::string in_, out_;
    std::size_t head_end_ = 0;
    std::size_t body_length_ = 0;
    bool chunked_ = false;
    char chunk_[16384];
};

}  // namespace

void HttpFront::Impl::accept() {
    acceptor.async_accept(ioc, [this](error_code ec, tcp::socket socket) {
        if (stopping) return;
        if (ec) {
            // Out of file descriptors (or similar): wait before trying again, doubling up to 1 s,
            // and log at most once per 10 s.
            backoff_s = std::clamp(backoff_s * 2, 0.01, 1.0);
            const double now = steady_seconds();
            if (!opt.quiet && now - last_accept_log_s >= 10) {
                last_accept_log_s = now;
                log_line("http", "accept error: " + ec.message() + " (backing off)");
            }
            accept_timer.expires_after(seconds(backoff_s));
            accept_timer.async_wait([this](error_code e) {
                if (!e && !stopping) accept();
            });
            return;
        }
        backoff_s = 0;
        error_code ignored;
        socket.set_option(tcp::no_delay(true), ignored);
        std::make_shared<FrontConnection>(*this, std::move(socket))->start();
        accept();
    });
}

HttpFront::HttpFront(const Options& options, Metrics& metrics) : impl_(std::make_unique<Impl>(options, metrics)) {}
HttpFront::~HttpFront() = default;

int HttpFront::bind() {
    Impl& s = *impl_;
    error_code ec;
    const auto address = net::ip::make_address(s.opt.host, ec);
    if (ec) throw std::runtime_error("--host: not an IP address: " + s.opt.host);
    const tcp::endpoint ep(address, static_cast<unsigned short>(s.opt.port));
    s.acceptor.open(ep.protocol(), ec);
    if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) s.acceptor.bind(ep, ec);
    if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("cannot listen for HTTP on " + s.opt.host + ":" + std::to_string(s.opt.port) + ": " + ec.message());
    return s.acceptor.local_endpoint().port();
}

void HttpFront::serve(int upstream_port) {
    Impl& s = *impl_;
    s.upstream_port = upstream_port;
    s.accept();
    s.ioc.run();
}

void HttpFront::stop() {
    Impl& s = *impl_;
    net::post(s.ioc, [&s] {
        s.stopping = true;
        error_code ignored;
        s.acceptor.close(ignored);
        s.accept_timer.cancel();
        s.ioc.stop();
    });
}

}  // namespace hooke::server
