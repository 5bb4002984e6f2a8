#pragma once
/// The public HTTP port. cpp-httplib 0.11 gives a connection a worker thread as soon as it is
/// accepted and keeps it for as long as the client dribbles bytes, and it cannot cap connections
/// per address; so the public port is this front (asio, one thread, all asynchronous), which:
/// - caps open connections per client address (429),
/// - reads the request head within --header-timeout and the body within --request-timeout,
///   buffering both, so httplib only ever sees complete requests and its threads never wait on a
///   client (408 / 431 / 413 otherwise),
/// - refuses ambiguous framing (Content-Length with Transfer-Encoding, repeated or non-numeric
///   Content-Length, any coding but chunked: 400), compressed bodies (415), multi-range (416),
/// - answers GET /healthz itself, so health stays visible while the API is saturated,
/// - then forwards the request to httplib on a loopback port with "Connection: close" and the
///   client address in X-Hooke-Peer, and relays the response.
#include <memory>

#include "metrics.hpp"
#include "options.hpp"

namespace hooke::server {

class HttpFront {
public:
    HttpFront(const Options& options, Metrics& metrics);
    ~HttpFront();
    /// Bind the public listener (options.host, options.port); returns the port. Throws on failure.
    int bind();
    /// Serve until stop(), forwarding to httplib at 127.0.0.1:`upstream_port` (blocking).
    void serve(int upstream_port);
    /// Thread-safe.
    void stop();

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

/// The header through which the front tells httplib the client's address.
inline constexpr const char* peer_header = "X-Hooke-Peer";

}  // namespace hooke::server
