#pragma once
/// Simulation sessions behind the WebSocket listener, independent of Beast: private sessions (one
/// per connection), class sessions (a teacher drives, students watch), frame scheduling at each
/// client's subscribed rate (newest frame only), per-connection rate limits. Every call comes from
/// the WebSocket io thread; messages that cost real work (load, edit, advise, get_scene, ...) run on
/// a small pool of worker threads, one job per session at a time, and their replies come back to
/// the io thread through the transport's post function, so the io thread only ever does bounded work.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "classes.hpp"
#include "classroom.hpp"
#include "handins.hpp"
#include "hooke/controller.hpp"
#include "lessons.hpp"
#include "metrics.hpp"
#include "options.hpp"
#include "sim_pool.hpp"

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
    std::string room;                 ///< class this client joined as a named student (server/explore.cpp)
    std::string name;                 ///< its display name in that class's roster
};

/// A message waiting for its session's worker job to finish (kept in order per session).
struct Pending {
    /// describe: a late joiner's catch-up; hook: io-thread work that needs the session idle
    enum class Kind { message, describe, hook } kind = Kind::message;
    std::function<void()> hook;
    std::uint64_t client = 0;   ///< sender's connection id (it may have closed meanwhile)
    Message msg;                ///< a message read and checked on the io thread
    std::string text;           ///< a large message still unparsed: its worker reads it
    Role role = Role::solo;
    std::size_t bytes = 0;      ///< text size, for the per-session inbox cap
};

/// Runs jobs on a fixed number of threads, first come first served.
class WorkPool {
public:
    explicit WorkPool(std::size_t threads);
    ~WorkPool();
    void submit(std::function<void()> job);
    /// Finish the running jobs, drop the queued ones, join the threads.
    void stop();

private:
    std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<std::function<void()>> jobs_;
    std::vector<std::thread> threads_;
    bool stopping_ = false;
};

struct Session {
    std::unique_ptr<Controller> controller;
    std::vector<Client*> clients;
    std::string class_code;           ///< empty for a private session
    double last_tick_s = 0;           ///< steady time of the last advance [s]
    std::uint64_t steps_seen = 0;     ///< steps already counted in the metrics
    double ns_per_step = 1000;        ///< measured cost of one step (moving average) [ns]
    const Simulation* cost_sim = nullptr;  ///< the model ns_per_step was measured on
    std::size_t cost_elements = 0;    ///< its particles + springs
    bool busy = false;                ///< a worker owns the controller: the io thread must not touch it
    std::deque<Pending> inbox;        ///< messages behind the running job
    std::size_t inbox_bytes = 0;
    std::string explore_of;           ///< a student's explore session: its class code (owned by the class)
    std::string explorer;             ///< that student's name
    // resume (server/resume.cpp): a private session outlives its connection for a grace period
    std::string resume_key;           ///< SHA-256 of its current resume token (empty: none)
    double parked_since_s = -1;       ///< steady time it lost its last client; < 0: not parked
    // persistence (server/class_persist.cpp): what the class store last received
    double saved_s = -1e9;            ///< steady time of the last saved state [s]
    const Simulation* saved_sim = nullptr;
    std::uint64_t saved_revision = 0;
    double saved_t = -1;
};

class ClassStore;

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

    /// How the hub hands a worker's result back to the io thread (the transport's post).
    void set_io_post(std::function<void(std::function<void()>)> post) { post_io_ = std::move(post); }
    /// Stop the worker threads (after the io loop stopped; their late results are dropped).
    void stop_workers();

    /// Persist class sessions in this store (server/class_persist.cpp); null: classes live in memory.
    void set_class_store(ClassStore* store) { store_ = store; }
    /// Create the session of a class restored from the store, at its saved state (before serving).
    /// Returns "" or what was wrong with the saved state (the class then starts empty).
    std::string restore_class(const std::string& code, const std::string& saved_json);
    /// The roster of a class restored from the store (JSON array of {name, joined_ms, last_seen_ms}
    /// or of names): every student not connected until they join again with the same name.
    /// Returns "" or what was refused.
    std::string restore_roster(const std::string& code, const std::string& roster_json);

    std::size_t session_count() const { return sessions_.size(); }
    /// Where hand-ins and the activity log go (server/handins.hpp); none: not recorded.
    void set_records(ClassRecords* records) { records_ = records; }
    ControllerLimits controller_limits() const;

private:
    Session* new_session(const std::string& class_code, double now_s);
    void detach(Client& c);
    void attach(Client& c, Session* s, Role role, double now_s);
    void deliver(Session& s, Reply&& r, Client* sender);
    void send_frame_now(Session& s, Client* only = nullptr);
    std::shared_ptr<const std::vector<std::uint8_t>> encode(Session& s, bool strains);
    void handle_class_message(Client& c, const Message& m, double now_s);
    void pump(Session& s);
    /// Queue one message (read in p.msg, or raw in p.text) on its session's worker and pump it,
    /// or answer `busy` (echoing `req`) when the session's inbox would exceed --max-inbox-bytes.
    void enqueue(Session& s, Client& c, Pending p, const nlohmann::json* req);
    void finish(Session* s, std::uint64_t client, Reply&& r, double ns);
    void drop_session(Session* s);
    void send_describe(Session& s, Client& c);
    /// Send `c` the session's describe now, or queue it behind the work the session has queued
    /// (its worker is busy): `c` then sees the state that work leaves.
    void describe_when_idle(Session& s, Client& c);
    bool join_allowed(Client& c, double now_s);
    void end_gone_classes();
    void error(Client& c, const std::string& code, const std::string& pointer, const std::string& message,
               const nlohmann::json* req = nullptr);
    /// Send an error event and count it.
    void send_error(Client& c, const nlohmann::json& event);
    // resume (server/resume.cpp)
    void offer_resume(Client& c, Session& s);
    /// A private session that lost its last client: keep it (paused clock) for --resume-minutes.
    bool park(Session* s);
    void handle_resume(Client& c, const Message& m, double now_s);
    void expire_parked(double now_s);
    /// Drop the oldest parked session but `keep` (to make room); false when there is none.
    bool evict_parked(const Session* keep = nullptr);
    void forget_resume(Session* s);
    // persistence (server/class_persist.cpp)
    void persist_classes(double now_s);
    void persist_rosters();

    std::size_t viewers_of(const Session& s) const;
    void notify_viewer_count(Session& s);
    /// Run `fn` on the io thread once no worker owns `s` (at once when it is idle), in order.
    void when_idle(Session& s, std::function<void()> fn);

    // Classes' rosters, explore mode and hand-ins (server/explore.cpp, server/handin_hub.cpp).
    void room_hosted(Client& c, const std::string& code);
    bool room_joined(Client& c, const std::string& code, const std::string& name, double now_s);
    void room_left(Client& c, bool closed);
    void room_ended(const std::string& code);
    void handle_room_message(Client& c, const Message& m, double now_s);
    void room_observe(Session& s, const Reply& r);
    void room_tick(double now_s);
    void send_roster(ClassRoom& room);
    void explore_student(ClassRoom& room, Client& c, const nlohmann::json& load);
    void release_explore(ClassRoom& room, Session& es);
    void follow_student(ClassRoom& room, Client& c, Session& target, Role role);
    void set_mode(ClassRoom& room, ClassRoom::Mode mode, const std::string& shown, Client* teacher, const nlohmann::json* req);
    void post_message(Session& s, std::uint64_t client, const nlohmann::json& msg, Role role);
    void send_class_state(ClassRoom& room, Client& c, const char* role);
    Client* room_client(std::uint64_t id);
    void handin(Client& c, ClassRoom& room, const Message& m);
    void handin_done(const std::string& code, std::uint64_t id, std::uint64_t client, const std::string& student,
                     const HandinResult& r);
    nlohmann::json student_row(ClassRoom& room, const std::string& name);

    const Options& opt_;
    LessonLibrary& lessons_;
    ClassRegistry& classes_;
    Metrics& metrics_;
    std::vector<std::unique_ptr<Session>> sessions_;
    std::map<std::string, Session*> class_sessions_;
    std::unique_ptr<Controller> idle_;  ///< answers hello/ping/subscribe for clients without a session
    double last_expiry_check_s_ = 0;
    std::map<std::uint64_t, Client*> clients_;          ///< open connections by id
    std::vector<std::unique_ptr<Session>> zombies_;     ///< dropped while a worker still held them
    struct Bucket { double tokens = 0, time_s = 0; };
    std::map<std::string, Bucket> join_buckets_;        ///< class join/host attempts per address
    std::function<void(std::function<void()>)> post_io_;
    std::unique_ptr<WorkPool> pool_;
    std::map<std::string, ClassRoom> rooms_;            ///< class code -> roster, mode, explore sessions
    ClassRecords* records_ = nullptr;
    std::size_t handins_in_flight_ = 0;
    std::unique_ptr<SimPool> sim_pool_;                 ///< steps the playing sessions each tick (--sim-threads)
    std::map<std::string, Session*> resumable_;         ///< by SHA-256 of the resume token
    ClassStore* store_ = nullptr;
};

}  // namespace hooke::server
