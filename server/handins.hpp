#pragma once
/// Hand-ins (a student's measured answer with the run it came from, re-run by the server and
/// marked verified or not) and each class's activity log, downloadable by the teacher as CSV.
/// verify_handin is pure (a worker thread runs it); ClassRecords is shared by the WebSocket hub
/// (writes) and the HTTP threads (CSV downloads), so it is locked.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/scene.hpp"

namespace hooke::server {

/// Milliseconds since the Unix epoch (system clock): the time stamp of class records (hand-ins,
/// the activity log, the roster's joined and last-seen times).
std::int64_t now_ms();

/// A hand-in's run, read from the message on the io thread (cheap checks only).
struct HandinRequest {
    std::string answer;           ///< the student's words, e.g. "period 2.56 s at k = 1e4"
    std::string quantity;         ///< a diagnostic ("total", "t", "comz", ...) or an observable of `analysis`
    double value = 0;             ///< the student's value
    std::string scene_text;       ///< the scene (run.scene as JSON text, or the lesson's scene.json)
    std::string lesson;           ///< run.lesson when the scene came from a lesson
    std::uint64_t steps = 0;      ///< run.steps
    std::optional<double> dt;     ///< run.dt (else the scene's)
    std::optional<std::string> integrator;  ///< run.integrator (else the scene's)
    std::string analysis;         ///< run.analysis: "pendulum", "top", ... (analyze_lesson kinds)
    std::optional<std::string> hash;        ///< run.hash: the student's state hash after `steps` (16 hex digits)
};

/// What the server computed.
struct HandinResult {
    bool verified = false;
    bool computed_ok = false;     ///< a value was computed (false: the run failed or was refused)
    double computed = 0;
    std::string computed_hash;    ///< state hash after `steps` (16 hex digits)
    std::string reason;           ///< why not verified (or "agrees within 0.5 %")
    std::uint64_t steps = 0;
    double seconds = 0;           ///< wall time of the re-run [s]
};

/// Relative tolerance of a verified value: |value - computed| <= tol * |computed| (or <= tol when
/// computed == 0). The student reads a value off a plot or a readout to three or four digits.
inline constexpr double handin_tolerance = 5e-3;

/// The diagnostic quantities a hand-in may name (the `hooke run` CSV columns but the tracked ones).
const std::vector<std::string>& handin_diagnostics();

/// Read and check a hand-in message's fields (answer, quantity, value, run{scene|lesson, steps,
/// dt, integrator, analysis, hash}). Throws MessageError-like std::invalid_argument with
/// "/pointer: message" text. `lesson_scene` resolves run.lesson to its scene.json text.
HandinRequest read_handin(const nlohmann::json& msg, std::size_t max_steps,
                          const std::function<std::optional<std::string>(const std::string&)>& lesson_scene);

/// Re-run the hand-in: compile the scene (limits), step it `steps` times (hash), measure the
/// quantity; refuse runs above `max_work` = steps x (particles + springs) or `max_seconds` of wall
/// time. Deterministic: the same scene, dt, integrator and steps give the same hash as any session.
HandinResult verify_handin(const HandinRequest& h, const Limits& limits, double max_work, double max_seconds);

/// A stored hand-in.
struct HandinRecord {
    std::uint64_t id = 0;
    std::int64_t time_ms = 0;
    std::string student;
    HandinRequest request;
    HandinResult result;
    bool checked = false;
};

/// One activity log line.
struct ActivityRecord {
    std::int64_t time_ms = 0;
    std::string kind;     ///< join, rejoin, disconnect, leave, mode, edit, load, handin, pause, push, show
    std::string student;  ///< empty for the teacher
    std::string detail;
};

/// A hand-in record as JSON (what the class store keeps) and back; the latter throws
/// std::invalid_argument naming the field that is missing or of the wrong type or size.
nlohmann::json handin_record_json(const HandinRecord& h);
HandinRecord handin_record_from_json(const nlohmann::json& j);

class ClassStore;
struct StoredRecords;

/// Per class: its hand-ins and activity log, kept while the class lives and `retention_days`
/// after it ended, then deleted. Downloads need the class's teacher token (only its SHA-256 is
/// kept). With a class store, every change is also queued to DATA_DIR/classes.db, so the records
/// survive a restart or kill -9.
class ClassRecords {
public:
    ClassRecords(double retention_days, std::size_t max_handins, std::size_t max_log, double class_hours = 12);
    /// A new class (POST /api/classes): its token authorises the downloads. A class that is never
    /// closed counts as ended `class_hours` after this.
    void open(const std::string& code, const std::string& token);
    /// The class ended (by its teacher or expired): kept `retention_days` from now.
    void close(const std::string& code);
    void log(const std::string& code, std::string kind, std::string student, std::string detail);
    /// A new hand-in waiting for its check; nullopt when the class has `max_handins` already.
    std::optional<std::uint64_t> add_handin(const std::string& code, const std::string& student, const HandinRequest& r);
    void set_result(const std::string& code, std::uint64_t id, const HandinResult& r);
    enum class Check { ok, unknown, forbidden };
    /// CSV of the hand-ins / the activity log, when `token` is the class's teacher token.
    Check handins_csv(const std::string& code, const std::string& token, std::string& out);
    Check activity_csv(const std::string& code, const std::string& token, std::string& out);
    /// Delete what is past its retention (called by every method; exposed for the tests' clock).
    void purge(std::chrono::system_clock::time_point now);
    std::size_t class_count();
    /// Write every change to this store from now on (null: memory only).
    void set_store(ClassStore* store) { store_ = store; }
    /// A class's records read back from the store at start. Hand-ins whose check had not
    /// finished when the server stopped are marked not verified (their run is not kept to re-run).
    /// Returns what was refused ("" when nothing).
    std::string restore(const StoredRecords& r);

private:
    struct Entry {
        std::string token_hash;  ///< SHA-256 of the teacher token
        std::optional<std::chrono::system_clock::time_point> ended;
        std::chrono::system_clock::time_point expires;  ///< latest end: creation + class lifetime
        std::vector<HandinRecord> handins;
        std::vector<ActivityRecord> log;
        std::size_t log_dropped = 0;
        std::uint64_t next_id = 1;
        std::uint64_t next_seq = 1;  ///< the next log line's number in the class store
    };
    Entry* find_locked(const std::string& code);
    std::mutex mutex_;
    std::map<std::string, Entry> classes_;
    std::chrono::system_clock::duration retention_, lifetime_;
    std::size_t max_handins_, max_log_;
    ClassStore* store_ = nullptr;
};

/// One CSV field: quoted when needed (RFC 4180); a text field that starts with = + - @ or a tab
/// gets a leading ' so that a spreadsheet never reads it as a formula.
std::string csv_text(const std::string& s);
std::string csv_number(double v);

}  // namespace hooke::server
