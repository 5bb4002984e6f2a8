#pragma once
/// The session state machine of docs/protocol.md, shared by both transports: the server's WebSocket
/// sessions and the browser's Web Worker (wasm). It owns a Simulation, takes JSON messages and
/// returns JSON events (nlohmann::json values, serialised once by the transport with event_text())
/// plus what the transport must do (send a frame, change a subscription). No clocks, threads,
/// sockets or files here: the transport passes its wall time to advance() and resolves lessons
/// through a callback.
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/observables.hpp"
#include "hooke/simulation.hpp"

namespace hooke {

/// The files of one lesson (lessons/NN-name/ on the server, bundled in the browser).
struct LessonFiles {
    std::string id;             ///< folder name, e.g. "02-top"
    std::string scene_json;     ///< scene.json text
    std::string lesson_md;      ///< lesson.md text
    std::string expected_json;  ///< expected.json text (may be empty)
    std::string lesson_json;    ///< lesson.json text: its "title" names the loaded lesson
};

/// Finds a lesson by id; nullopt when there is none. Must not throw for an unknown id.
using LessonResolver = std::function<std::optional<LessonFiles>(const std::string& id)>;

/// Everything a session may be asked to do, bounded (all configurable by the transport).
struct ControllerLimits {
    Limits scene;                              ///< particles / springs / planes per scene
    std::size_t max_message_bytes = 1 << 20;   ///< largest accepted text message [bytes]
    double max_messages_per_s = 100;           ///< enforced by the transport; reported in hello [1/s]
    std::size_t max_step_n = 100000;           ///< largest n of one "step" message [steps]
    std::size_t max_steps_per_advance = 200000;///< catch-up cap per advance() call [steps]
    double max_catchup_s = 0.25;               ///< wall time one advance() may make up [s]
    double min_rate = 1e-3;                    ///< slowest real-time rate [-]
    double max_rate = 100;                     ///< fastest real-time rate [-]
    double max_frame_hz = 120;                 ///< highest subscription rate [1/s]
    std::size_t max_snapshots = 16;            ///< stored snapshots (oldest dropped) [-]
    /// The history ring buffer (seek): states at history_hz of wall time while playing (and after
    /// every step, edit, load), the last history_seconds of them, and at most max_history_bytes of
    /// states (a large scene keeps fewer seconds). Memory: at most max_history_bytes plus one
    /// scene spec per edit revision in it.
    double history_seconds = 60;               ///< [s of wall time]
    double history_hz = 30;                    ///< [1/s]
    std::size_t max_history_bytes = 64u << 20; ///< [bytes]
    /// false: "step" runs its n steps inside handle(). true (the server): handle() only queues
    /// them and advance() takes them within the transport's per-tick budget, so one large step
    /// never holds the thread that serves other sessions.
    bool defer_steps = false;
};

/// Who sent a message: a private session, the teacher driving a class, or a read-only student.
enum class Role { solo, teacher, viewer };

/// Session status as carried in events and frames (frame header codes in parentheses).
enum class SessionStatus : std::uint32_t { empty = 0, paused = 1, playing = 2, unstable = 3 };

/// A client's frame subscription.
struct Subscription {
    double rate_hz = 30;   ///< frames per second; 0 stops frames [1/s]
    bool strains = false;  ///< include spring strains in frames
};

/// Bit of a Role in MessageType::roles.
constexpr unsigned role_bit(Role r) { return 1u << static_cast<unsigned>(r); }
inline constexpr unsigned all_roles = role_bit(Role::solo) | role_bit(Role::teacher) | role_bit(Role::viewer);

/// One row of the protocol's message table (docs/protocol.md "The message table"): what a client
/// message of this type may carry, who may send it and where it runs.
struct MessageType {
    std::string_view type;                 ///< the message's "type"
    std::vector<std::string_view> fields;  ///< fields allowed besides "type" and "req"
    unsigned roles = all_roles;            ///< role_bit() of each role that may send it
    bool transport = false;                ///< handled by the transport (class server), not the Controller
    bool cheap = false;                    ///< bounded work, no scene parsing: a server may answer it inline
    bool needs_session = true;             ///< false: answered without a simulation (hello, ping, subscribe)
};

/// A client message read once: parsed (parse_json_guarded, its size and depth limits) and checked
/// against the message table (an object, "req" of at most 64 characters of JSON, a known string
/// "type", only that type's fields, a role that may send it).
struct Message {
    nlohmann::json msg;                 ///< the parsed message (null when it was not JSON)
    const MessageType* kind = nullptr;  ///< its row of the table; null when refused
    nlohmann::json error;               ///< the "error" event when refused (null when accepted)
    Role role = Role::solo;             ///< who sent it
    bool ok() const { return kind != nullptr; }
    /// The message's "req" when it is valid (echoed on the events that answer it), else null.
    const nlohmann::json* req() const;
};

/// An event as the text a transport sends: compact JSON, invalid UTF-8 replaced (never throws).
std::string event_text(const nlohmann::json& event);

/// What handling a message (or advancing time) produced.
struct Reply {
    std::vector<nlohmann::json> reply;      ///< events for the sender only
    std::vector<nlohmann::json> broadcast;  ///< events for every client of the session, sender included
    bool frame = false;                  ///< the state changed: send every client a frame now
    std::optional<Subscription> subscribe;  ///< the sender asked for this subscription
    void merge(Reply&& other);
};

/// Binary frame layout constants (docs/protocol.md "Frames").
namespace frame_format {
inline constexpr std::uint32_t magic = 0x52464B48;  ///< bytes 'H' 'K' 'F' 'R'
inline constexpr std::uint16_t version = 1;
inline constexpr std::size_t header_bytes = 56;
inline constexpr std::uint16_t flag_strains = 1;
inline constexpr std::uint16_t flag_behind = 2;
/// Bit 2: the frame ends with the watched series (u32 count w, u32 0, f64[w]; docs/protocol.md "watch").
inline constexpr std::uint16_t flag_watch = 4;
/// Names of the float64 diagnostics, in frame order (the first 17 are the `hooke run` CSV columns).
const std::vector<std::string>& diagnostic_names();
/// Their units, in the same order ("-" for pure numbers and counts).
const std::vector<std::string>& diagnostic_units();
/// Position of a named diagnostic in the frame (throws std::out_of_range for an unknown name).
std::size_t diagnostic_index(std::string_view name);
}  // namespace frame_format

/// A decoded frame (tests, benchmarks, fuzzing; the browser decodes with DataView).
struct FrameView {
    std::uint16_t version = 0, flags = 0;
    std::uint32_t sequence = 0, status = 0, n = 0, springs = 0, revision = 0;
    double t = 0;                   ///< [s]
    double send_ms = 0;             ///< [ms since epoch]
    std::uint64_t hash = 0;
    std::vector<double> diagnostics;
    std::vector<float> positions;   ///< 3n [m]
    std::vector<float> strains;     ///< springs, when flag_strains [-]
    std::vector<double> watch;      ///< the watched series, when flag_watch (order of "watching")
};

struct LessonMeta;

/// One series of a "watch" message: a particle's coordinate or speed, or a spring's length or strain.
struct WatchSeries {
    bool spring = false;       ///< false: a particle
    std::string id;            ///< particle id, or spring id
    std::string quantity;      ///< particle: x, y, z, vx, vy, vz, speed; spring: length, strain
    std::string key;           ///< "x:ID", "speed:ID", "length:ID" ... (the page's series key)
    std::string unit;          ///< "m", "m/s", "-"
};
/// Parse a frame; nullopt when the bytes are not a well-formed version-1 frame.
std::optional<FrameView> decode_frame(const std::uint8_t* data, std::size_t size);
/// The top's spin about its figure axis e3 (pivot role -> axis role), (L . e3) / (e3 . I . e3)
/// (frame diagnostic `spin`); NaN when the scene is not a top.
double top_spin(const Model& m, const State& s, const Diagnostics& g);

class Controller {
public:
    /// `transport` is reported in hello ("server" or "worker").
    explicit Controller(ControllerLimits limits = {}, LessonResolver lessons = {},
                        std::string transport = "server");
    ~Controller();
    Controller(Controller&&) noexcept;
    Controller& operator=(Controller&&) noexcept;

    /// Handle one text message from a client with the given role. Never throws: every problem
    /// becomes an "error" event in Reply::reply and leaves the session unchanged.
    Reply handle(std::string_view text, Role role = Role::solo);
    /// The same for a message already parsed by parse_json_guarded.
    Reply handle_parsed(nlohmann::json msg, Role role = Role::solo);
    /// The same for a message already read by read_message()/check_message() (the server reads
    /// once on its io thread): a refused one answers with its error event.
    Reply handle(Message m);

    /// Parse `text` (at most `max_bytes`, nesting at most json_max_depth) and check it.
    static Message read_message(std::string_view text, Role role, std::size_t max_bytes);
    /// Check an already parsed message against the message table.
    static Message check_message(nlohmann::json msg, Role role);
    /// The message table: every client message type of docs/protocol.md, in its order.
    static const std::vector<MessageType>& message_types();

    /// Advance simulated time by rate * wall_seconds while playing (bounded catch-up).
    /// `max_steps` (0: limits().max_steps_per_advance) lets a transport share its time between
    /// sessions; a capped call drops the remaining debt and sets `behind`.
    Reply advance(double wall_seconds, std::size_t max_steps = 0);

    /// Encode the current state as a binary frame (increments the sequence).
    void encode_frame(std::vector<std::uint8_t>& out, double send_ms, bool strains);
    std::vector<std::uint8_t> frame(double send_ms, bool strains = false);

    /// The "hello" event for a client of this role (servers send it when a connection opens): the
    /// single source of the limits, the diagnostics layout (names, units) and the integrators.
    nlohmann::json hello(Role role) const;
    /// The events describing the current session ("loaded", "status", "advisor") for a client that
    /// joins late; only "status" when nothing is loaded.
    std::vector<nlohmann::json> describe() const;

    SessionStatus status() const { return status_; }
    bool loaded() const { return sim_ != nullptr; }
    /// Whether the session computes the live readouts (period, nutation period, precession rate,
    /// hooke/readouts.hpp) now: the loaded lesson's observables need them, or a client asked for
    /// them (`measure`). Off, the frames' readout slots are NaN and the `readouts` event's null.
    bool readouts_on() const { return sim_ && readouts_sim_ == sim_.get() && readouts_live_; }
    const Simulation* simulation() const { return sim_.get(); }
    double rate() const { return rate_; }
    bool behind() const { return behind_; }
    /// Steps of deferred "step" messages not taken yet (limits().defer_steps).
    std::size_t pending_steps() const { return pending_steps_; }
    std::uint32_t sequence() const { return sequence_; }
    const ControllerLimits& limits() const { return limits_; }
    /// Lesson id of the current scene, or empty.
    const std::string& lesson() const { return lesson_id_; }

    /// The session as one JSON document (docs/protocol.md "Saved sessions"): the current (edited)
    /// scene, the state (t, x, v, W; doubles written so that they read back bit-identical), the
    /// energy reference, the lesson, status and rate. Null when nothing is loaded.
    nlohmann::json saved() const;
    /// Load a document written by saved() (or anything claiming to be one: it is checked like a
    /// scene load, within this controller's limits). The session pauses at the saved state and
    /// the reply broadcasts "loaded" (reason "restore"), "status", "advisor" and a frame. A bad
    /// document leaves the session unchanged and the reply holds an "error" event whose pointer
    /// names the bad field of the document.
    Reply restore_saved(const nlohmann::json& doc);

    /// The "params" object of a coded message (docs/protocol.md, "Message codes"): each parameter by
    /// name, a number (null where it is not finite: an unbounded value) or a text.
    static nlohmann::json message_params_json(const MessageParams& params);
    /// An "error" event. `pointer` is a JSON pointer into the message.
    static nlohmann::json error_event(std::string_view code, std::string_view pointer,
                                      std::string_view message, const nlohmann::json* req = nullptr);

private:
    struct Route;  // a MessageType with its handler (controller.cpp)
    static const std::vector<Route>& routes();
    Reply dispatch(const Route& route, const nlohmann::json& msg, Role role);
    Reply on_hello(const nlohmann::json& msg, Role role);
    Reply on_load(const nlohmann::json& msg, Role role);
    Reply on_play(const nlohmann::json& msg, Role role);
    Reply on_pause(const nlohmann::json& msg, Role role);
    Reply on_step(const nlohmann::json& msg, Role role);
    Reply on_reset(const nlohmann::json& msg, Role role);
    Reply on_set_rate(const nlohmann::json& msg, Role role);
    Reply on_edit(const nlohmann::json& msg, Role role);
    Reply on_set_shorthand(const nlohmann::json& msg, Role role);
    Reply on_snapshot(const nlohmann::json& msg, Role role);
    Reply on_restore(const nlohmann::json& msg, Role role);
    Reply on_subscribe(const nlohmann::json& msg, Role role);
    Reply on_get_scene(const nlohmann::json& msg, Role role);
    Reply on_advise(const nlohmann::json& msg, Role role);
    Reply on_ping(const nlohmann::json& msg, Role role);
    Reply on_class_message(const nlohmann::json& msg, Role role);
    // controller_interact.cpp: drag, readouts, history
    Reply on_grab(const nlohmann::json& msg, Role role);
    Reply on_drag(const nlohmann::json& msg, Role role);
    Reply on_release(const nlohmann::json& msg, Role role);
    Reply on_measure(const nlohmann::json& msg, Role role);
    Reply on_history(const nlohmann::json& msg, Role role);
    Reply on_seek(const nlohmann::json& msg, Role role);
    nlohmann::json drag_event(const char* action) const;
    nlohmann::json readouts_event() const;
    /// The readouts' values now (all NaN while they are off).
    ReadoutValues readout_values() const;
    /// Turn the Simulation's readouts on or off as lesson_readouts_ and readouts_asked_ say
    /// (restarted when they come on). Runs whenever sim_ or either flag changes.
    void apply_readouts();
    nlohmann::json history_event() const;
    /// Keep the current state in the history (dropping any entries at or after its time first).
    void record_history();
    void clear_history();
    Reply on_set_param(const nlohmann::json& msg, Role role);  // controller_lesson.cpp
    Reply on_watch(const nlohmann::json& msg, Role role);      // controller_watch.cpp
    // controller_strobe.cpp: the stroboscope
    Reply on_strobe(const nlohmann::json& msg, Role role);
    nlohmann::json strobe_event() const;
    /// sim_->step(n), split at the stroboscope's flashes (the same steps) when it is on.
    void step_strobed(std::size_t n);
    /// The current state becomes a flash when it moved by anything but step_strobed.
    void strobe_sync();
    void strobe_flash();
    /// Simulated time between flashes: 1/hz, or one spin period 2 pi / |spin|; NaN when none.
    double strobe_interval() const;
    void need_scene() const;
    void need_stable() const;
    Reply do_load(const nlohmann::json& msg);
    Reply do_edit(const nlohmann::json& edits, const std::string& pointer, bool is_array);
    nlohmann::json status_event() const;
    nlohmann::json loaded_event(const char* reason) const;
    nlohmann::json advisor_event() const;
    void set_status(SessionStatus s, Reply& out);
    void refresh_advisor();
    /// The common end of load, reset and restore: the new status, no time or steps owed, the advisor
    /// at the new state, and the events `loaded` (reason), `status` (and `advisor`) plus a frame.
    Reply restarted(const char* reason, SessionStatus status, bool with_advisor);
    /// The lesson's parameters (with their current values) and theory, for the loaded event.
    void add_lesson_fields(nlohmann::json& loaded) const;
    /// Keep the lesson.json of a loaded lesson (parameters, generator, analysis) and its defaults.
    void adopt_lesson(const std::string& lesson_json);
    /// Recompute the theory values of the lesson's analysis for the current scene.
    void refresh_theory();
    /// The particles (model order ids) or springs (ids) a live parameter edits.
    void find_param_targets();
    nlohmann::json watching_event() const;
    /// The watched series' values at the current state (NaN where a target no longer exists).
    void watch_values(std::vector<double>& out) const;

    // Configuration: fixed at construction.
    ControllerLimits limits_;
    LessonResolver lessons_;
    std::string transport_;       ///< "server" or "worker", named in errors and hello

    // Run-time state: the session's simulation and its real-time stepping.
    std::unique_ptr<Simulation> sim_;
    std::string lesson_id_, lesson_title_;
    SessionStatus status_ = SessionStatus::empty;
    double rate_ = 1.0;           ///< simulated seconds per wall second
    double debt_ = 0;             ///< simulated time owed to real time [s]
    bool behind_ = false;
    std::size_t pending_steps_ = 0;  ///< deferred steps (defer_steps)
    double since_capped_ = 0;     ///< wall time since the catch-up cap last hit [s]
    std::uint32_t sequence_ = 0;
    double omega_max_ = 0;        ///< cached from the advisor at load/edit [rad/s]
    double h_omega_limit_ = 0;    ///< the integrator's h*omega limit (inf: unconditional)
    TopTrace top_trace_;          ///< the top's tilt and precession angle, frame by frame
    std::uint64_t advice_seen_ = 0;  ///< the Simulation's advice_revision() that report_ holds
    StabilityReport report_;      ///< the advisor's last report (it costs milliseconds: once per change)
    std::map<std::string, Snapshot> snapshots_;
    std::deque<std::string> snapshot_order_;

    /// One state of the history: the core's double-precision state, so resuming from it is exact.
    struct HistoryEntry {
        std::shared_ptr<const SceneSpec> spec;  ///< the scene it ran (shared by entries of one revision)
        State state;
        double energy_reference = 0, user_work = 0;
        std::size_t bytes = 0;                  ///< what it holds [bytes]
    };
    std::deque<HistoryEntry> history_;
    std::size_t history_bytes_ = 0;
    double history_wall_ = 0;                    ///< wall time since the last entry while playing [s]
    std::shared_ptr<const SceneSpec> history_spec_;  ///< the spec of revision history_rev_
    std::uint64_t history_rev_ = 0;
    /// After a seek: the time it went to; the next entry drops the entries after it (a new branch).
    std::optional<double> branch_t_;
    // The loaded lesson's parameters (set_param) and the watched series (watch).
    std::shared_ptr<const LessonMeta> lesson_meta_;   ///< lesson.json of the loaded lesson, or null
    std::map<std::string, double> param_values_;      ///< current value of each lesson parameter
    std::map<std::string, std::vector<std::string>> param_targets_;  ///< live m: particle ids; k, c: spring ids
    nlohmann::json theory_ = nlohmann::json::object(); ///< observable -> {label, unit, value}
    std::vector<WatchSeries> watch_;
    // The live readouts, computed only where asked for: by the loaded lesson (an observable named
    // for a period, a nutation or a precession) or by a client's `measure` (kept across loads until
    // a `measure` with on: false).
    bool lesson_readouts_ = false;
    bool readouts_asked_ = false;
    bool readouts_live_ = false;               ///< readouts_sim_ feeds its readouts every step
    const Simulation* readouts_sim_ = nullptr; ///< the Simulation apply_readouts() last set
    mutable std::vector<long> watch_index_;        ///< model index of each watched target (-1: gone)
    mutable std::uint64_t watch_revision_ = ~std::uint64_t{0};  ///< the revision watch_index_ was found at
    // The stroboscope ("strobe"): frames show the positions of the last flash.
    bool strobe_on_ = false;
    double strobe_hz_ = 0;                         ///< flashes per simulated second; 0: one per spin turn
    std::vector<double> strobe_x_;                 ///< positions at the last flash [m]
    double strobe_t_ = 0, strobe_period_ = 0;      ///< its time, the interval measured there [s]
    double strobe_next_ = 0;                       ///< the ideal time of the next flash [s]
    double strobe_cursor_t_ = 0;                   ///< the time step_strobed left the state at [s]
    std::uint64_t strobe_rev_ = 0;                 ///< the revision it stepped
};

}  // namespace hooke
