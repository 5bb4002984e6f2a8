#pragma once
/// Classes in SQLite (DATA_DIR/classes.db, beside scenes.db): what a server restart, or kill -9,
/// must not lose. One row per class: its join code, SHA-256 of its teacher token (never the
/// token), creation and last-activity times (system clock, ms), the class session's last saved
/// state (Controller::saved(): scene, parameters, state) and its roster (JSON array of the
/// students' display names). Creating and ending a class are written at once (a class exists only
/// after its row is durable); state saves are queued and written by the store's own thread, newest
/// per class only, so neither the network thread nor a tick ever waits for the disk.
/// Beside the classes, the same file keeps each class's hand-ins and activity log (tables
/// `records`, `handins`, `activity`; server/class_records_store.cpp): they outlive the class row
/// by --retention-days, and are written by the same thread, in order.
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

struct sqlite3;

namespace hooke::server {

struct StoredClass {
    std::string code;            ///< 6 characters of the join-code alphabet
    std::string token_hash;      ///< 64 hex digits
    long long created_ms = 0;    ///< ms since the epoch
    long long last_active_ms = 0;
    std::string state;           ///< Controller::saved() as JSON text, or empty
    std::string roster = "[]";   ///< JSON array
};

/// A class's hand-ins and activity log as stored (ClassRecords' durable copy).
struct StoredRecords {
    std::string code;
    std::string token_hash;      ///< SHA-256 of the teacher token (authorises the CSV downloads)
    long long ended_ms = -1;     ///< when the class ended (-1: not yet)
    long long expires_ms = 0;    ///< latest end: creation + --class-hours
    long long log_dropped = 0;   ///< activity events not logged (the log was full)
    struct Handin { long long id = 0; std::string record; };  ///< record: JSON text (handin_record_json)
    std::vector<Handin> handins;
    struct Line { long long seq = 0, time_ms = 0; std::string kind, student, detail; };
    std::vector<Line> log;
};

class ClassStore {
public:
    /// Opens DATA_DIR/classes.db (creating it). A file that is not a readable SQLite database is
    /// moved aside to classes.db.corrupt-<ms> (kept for inspection) and a new one is created;
    /// `note` then says so. Throws std::runtime_error only when no database can be created at all.
    ClassStore(const std::string& data_dir, std::size_t max_state_bytes, std::string* note = nullptr);
    ~ClassStore();
    ClassStore(const ClassStore&) = delete;
    ClassStore& operator=(const ClassStore&) = delete;

    /// Every row that is well-formed; each rejected row is deleted and described in `problems`.
    std::vector<StoredClass> load_all(std::vector<std::string>& problems);
    /// A new class (durable when this returns). Throws std::runtime_error on a database error.
    void insert(const StoredClass& c);
    /// The class ended or expired: its row goes (queued).
    void remove(const std::string& code);
    /// The class session's state and last activity (queued; a newer save replaces a queued one).
    void save_state(const std::string& code, std::string state_json, long long last_active_ms);
    /// The roster of a class (JSON array text; queued, newest per class only).
    void save_roster(const std::string& code, std::string roster_json);

    // Hand-ins and activity logs (server/class_records_store.cpp). Writes are queued and done by
    // the store's thread in the order they were made.
    void records_open(const std::string& code, const std::string& token_hash, long long expires_ms);
    void records_ended(const std::string& code, long long ended_ms);
    /// Insert or replace hand-in `id` of the class (its JSON record).
    void records_handin(const std::string& code, long long id, std::string record_json);
    void records_log(const std::string& code, long long seq, long long time_ms, const std::string& kind,
                     const std::string& student, const std::string& detail);
    /// How many activity events were not logged (queued, newest per class only).
    void records_dropped(const std::string& code, long long n);
    /// Delete a class's hand-ins and log (past its retention).
    void records_remove(const std::string& code);
    /// Every class's records, at most `max_handins` hand-ins and `max_log` log lines each, each
    /// field within the sizes the server accepts; what is refused is deleted and described in `problems`.
    std::vector<StoredRecords> load_records(std::vector<std::string>& problems, std::size_t max_handins,
                                            std::size_t max_log);

    /// Rows in the database (tests, metrics).
    long long count();
    /// Write what is queued, stop the writer thread, checkpoint and close (also the destructor).
    void close();
    const std::string& path() const { return path_; }

private:
    void open_db();
    void writer();
    /// Queue a write for the store's thread (run in order, inside its transaction).
    void queue_op(std::function<void(sqlite3*)> op);
    std::mutex db_mutex_;        ///< the connection
    sqlite3* db_ = nullptr;
    std::string path_;
    std::size_t max_state_bytes_;

    std::mutex queue_mutex_;
    std::condition_variable cv_;
    struct Save { std::string state; long long last_active_ms = 0; };
    std::map<std::string, Save> saves_;
    std::set<std::string> removes_;
    std::map<std::string, std::string> rosters_;
    std::map<std::string, long long> dropped_;
    std::deque<std::function<void(sqlite3*)>> ops_;
    bool stopping_ = false;
    std::thread thread_;
};

}  // namespace hooke::server
