#pragma once
/// The WebSocket listener (Boost.Beast, in ws_server.cpp only: the slow file to compile).
/// One io thread runs the acceptor, every connection and the session clock.
#include <memory>

#include "session_hub.hpp"

namespace hooke::server {

class WsServer {
public:
    WsServer(const Options& options, SessionHub& hub, Metrics& metrics);
    ~WsServer();
    /// Bind and listen; returns the port (the free one chosen when options.ws_port is 0). Throws on failure.
    int bind();
    /// Run the io thread until stop() (blocking).
    void serve();
    /// Close every session (going away), stop accepting, and make serve() return. Thread-safe.
    void stop();

    struct Impl;  ///< Beast state, defined in ws_server.cpp

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace hooke::server
