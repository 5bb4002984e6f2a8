#pragma once
/// The HTTP listener (cpp-httplib): static web root and the JSON API (docs/server.md).
#include <memory>
#include <string>

#include "classes.hpp"
#include "handins.hpp"
#include "lessons.hpp"
#include "metrics.hpp"
#include "options.hpp"
#include "scene_store.hpp"

namespace httplib {
class Server;
}

namespace hooke::server {

class RunGate;

class HttpApi {
public:
    HttpApi(const Options& options, LessonLibrary& lessons, SceneStore& store, ClassRegistry& classes,
            Metrics& metrics);
    ~HttpApi();
    /// Bind the internal listener on a free loopback port (the HttpFront forwards to it); returns
    /// the port. Throws on failure.
    int bind();
    /// Serve until stop() (blocking; run it on its own thread).
    void serve();
    void stop();
    /// The WebSocket port reported by /api/config (set once the WebSocket listener is bound).
    void set_ws_port(int port) { ws_port_ = port; }
    /// Classes' hand-ins and activity logs (POST /api/classes/{code}/handins, .../activity).
    void set_records(ClassRecords* records) { records_ = records; }

private:
    void routes();
    const Options& opt_;
    LessonLibrary& lessons_;
    SceneStore& store_;
    ClassRegistry& classes_;
    Metrics& metrics_;
    std::unique_ptr<httplib::Server> http_;
    std::unique_ptr<RunGate> runs_;
    int ws_port_ = 0;
    ClassRecords* records_ = nullptr;
};

}  // namespace hooke::server
