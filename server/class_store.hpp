#pragma once
/// Classes in SQLite (DATA_DIR/classes.db, beside scenes.db): what a server restart, or kill -9,
/// must not lose. One row per class: its join code, SHA-256 of its teacher token (never the
/// token), creation and last-activity times (system clock, ms), the class session's last saved
/// state (Controller::saved(): scene, parameters, state) and its roster (JSON array of the
/// students' display names). Creating and ending a class are written at once (a class exists only
/// after its row is durable); state saves are queued and written by the store's own thread, newest
/// per class only, so neither the network thread nor a tick ever waits for the disk.
#include <condition_variable>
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
    /// Rows in the database (tests, metrics).
    long long count();
    /// Write what is queued, stop the writer thread, checkpoint and close (also the destructor).
    void close();
    const std::string& path() const { return path_; }

private:
    void open_db();
    void writer();
    std::mutex db_mutex_;        ///< the connection
    sqlite3* db_ = nullptr;
    std::string path_;
    std::size_t max_state_bytes_;

    std::mutex queue_mutex_;
    std::condition_variable cv_;
    struct Save { std::string state; long long last_active_ms = 0; };
    std::map<std::string, Save> saves_;
    std::set<std::string> removes_;
    bool stopping_ = false;
    std::thread thread_;
};

}  // namespace hooke::server
