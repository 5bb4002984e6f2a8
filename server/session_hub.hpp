#pragma once
/// Simulation sessions behind the WebSocket listener, independent of Beast: private sessions (one
/// per connection), class sessions (a teacher drives, students watch), frame scheduling at each
/// client's subscribed rate (newest frame only), per-connection rate limits. Single-threaded:
/// every call comes from the WebSocket io thread.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "classes.hpp"
#include "hooke/controller.hpp"
#include "lessons.hpp"
#include "metrics.hpp"
#include "options.hpp"

namespace hooke::server {

struct Session;

/// One connected client, implemented by the transport.
class Client {
public:
    virtual ~Client() = default;
    /// Queue a JSON text event (in order).
    virtual void send_text(std::string text) = 0;
    /// Offer a frame: replaces any frame not yet written (newest frame only).
    virtual void send_frame(std::shared_ptr<const std::vector<std::uint8_t>> frame) = 0;
    /// Close after the queued events are written.
    virtual void close_after_send(std::string_view reason) = 0;

    // hub state (owned by SessionHub)
    std::uint64_t id = 0;
    std::string peer;                 ///< "address:port", for the log
    Role role = Role::solo;
    Session* session = nullptr;
    Subscription sub;                 ///< default 30 Hz, no strains
    double next_frame_s = 0;          ///< steady time of the next due frame [s]
    double tokens = 0;                ///< rate-limit bucket [messages]
    double bucket_time_s = 0;         ///< when the bucket was last refilled [s]
    double last_limit_error_s = -1e9; ///< last "rate_limited" error sent [s]
};

struct Session {
    std::unique_ptr<Controller> controller;
    std::vector<Client*> clients;
    std::string class_code;           ///< empty for a private session
    double last_tick_s = 0;           ///< steady time of the last advance [s]
    std::uint64_t steps_seen = 0;     ///< steps already counted in the metrics
    double ns_per_step = 1000;        ///< measured cost of one step (moving average) [ns]
};

class SessionHub {
public:
    SessionHub(const Options& options, LessonLibrary& lessons, ClassRegistry& classes, Metrics& metrics);
    ~SessionHub();

    /// A connection opened (after the handshake): sends hello. It has no session until its first
    /// message that needs one (then --max-sessions applies) or until it joins a class.
    /// Returns false when the transport should close it.
    bool on_open(Client& c, double now_s);
    /// One complete text message.
    void on_message(Client& c, std::string_view text, double now_s);
    /// A message that exceeded max_message_bytes (its bytes were discarded), or a binary message.
    void on_rejected(Client& c, std::size_t bytes, bool binary, double now_s);
    void on_close(Client& c);
    /// Advance every playing session to `now_s` (steady clock) and send the frames that are due.
    /// Stepping of all sessions together takes at most about `budget_s` of wall time per tick:
    /// each playing session gets an equal share, converted to steps with its measured step cost,
    /// so a heavy or saturated session never starves the others or the network.
    void tick(double now_s, double budget_s = 3e-3);
    /// Close every client (server shutdown).
    void shutdown(std::string_view reason);

    std::size_t session_count() const { return sessions_.size(); }
    ControllerLimits controller_limits() const;

private:
    Session* new_session(const std::string& class_code, double now_s);
    void detach(Client& c);
    void attach(Client& c, Session* s, Role role, double now_s);
    void deliver(Session& s, Reply&& r, Client* sender);
    void send_frame_now(Session& s, Client* only = nullptr);
    std::shared_ptr<const std::vector<std::uint8_t>> encode(Session& s, bool strains);
    void handle_class_message(Client& c, const std::string& type, std::string_view text, double now_s);
    void error(Client& c, const std::string& code, const std::string& pointer, const std::string& message,
               const std::string& req_json = "");
    std::size_t viewers_of(const Session& s) const;
    void notify_viewer_count(Session& s);

    const Options& opt_;
    LessonLibrary& lessons_;
    ClassRegistry& classes_;
    Metrics& metrics_;
    std::vector<std::unique_ptr<Session>> sessions_;
    std::map<std::string, Session*> class_sessions_;
    std::unique_ptr<Controller> idle_;  ///< answers hello/ping/subscribe for clients without a session
    double last_expiry_check_s_ = 0;
};

}  // namespace hooke::server
