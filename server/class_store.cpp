#include "class_store.hpp"

#include <sqlite3.h>

#include "class_code.hpp"
#include "sqlite_util.hpp"

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "digest.hpp"
#include <nlohmann/json.hpp>

#include "hooke/json_guard.hpp"

namespace hooke::server {

namespace {

using sql::exec;
using sql::Stmt;

long long now_ms() {
    using namespace std::chrono;
    return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}




}  // namespace

ClassStore::ClassStore(const std::string& data_dir, std::size_t max_state_bytes, std::string* note)
    : max_state_bytes_(max_state_bytes) {
    std::filesystem::create_directories(data_dir);
    path_ = (std::filesystem::path(data_dir) / "classes.db").string();
    try {
        open_db();
    } catch (const std::exception& e) {
        // Not a database we can read (garbage, truncated, another program's file): keep it for
        // whoever wants to look, and start an empty one. Saved scenes are in scenes.db, untouched.
        if (db_) sqlite3_close(db_);
        db_ = nullptr;
        const std::string aside = path_ + ".corrupt-" + std::to_string(now_ms());
        std::error_code ec;
        std::filesystem::rename(path_, aside, ec);
        for (const char* suffix : {"-wal", "-shm"}) std::filesystem::remove(path_ + suffix, ec);
        if (note) *note = path_ + " could not be read (" + e.what() + "); moved to " + aside + ", classes start empty";
        open_db();  // throws when even a fresh database cannot be made
    }
    thread_ = std::thread([this] { writer(); });
}

void ClassStore::open_db() {
    if (sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
        std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
        throw std::runtime_error("cannot open " + path_ + ": " + msg);
    }
    sqlite3_busy_timeout(db_, 5000);
    {
        Stmt check(db_, "PRAGMA quick_check");
        if (sqlite3_step(check.s) != SQLITE_ROW || sql::column_text(check.s, 0) != "ok")
            throw std::runtime_error("integrity check failed");
    }
    exec(db_, "PRAGMA journal_mode=WAL");
    exec(db_, "PRAGMA synchronous=FULL");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS classes (code TEXT PRIMARY KEY, token_hash TEXT NOT NULL, "
         "created_ms INTEGER NOT NULL, last_active_ms INTEGER NOT NULL, state TEXT, state_ms INTEGER, "
         "roster TEXT NOT NULL DEFAULT '[]')");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS records (code TEXT PRIMARY KEY, token_hash TEXT NOT NULL, ended_ms INTEGER, "
         "expires_ms INTEGER NOT NULL, log_dropped INTEGER NOT NULL DEFAULT 0)");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS handins (code TEXT NOT NULL, id INTEGER NOT NULL, record TEXT NOT NULL, "
         "PRIMARY KEY (code, id))");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS activity (code TEXT NOT NULL, seq INTEGER NOT NULL, time_ms INTEGER NOT NULL, "
         "kind TEXT NOT NULL, student TEXT NOT NULL, detail TEXT NOT NULL, PRIMARY KEY (code, seq))");
}

ClassStore::~ClassStore() { close(); }

void ClassStore::close() {
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        stopping_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    std::lock_guard<std::mutex> lock(db_mutex_);
    if (!db_) return;
    sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
    sqlite3_close(db_);
    db_ = nullptr;
}

std::vector<StoredClass> ClassStore::load_all(std::vector<std::string>& problems) {
    std::lock_guard<std::mutex> lock(db_mutex_);
    std::vector<StoredClass> out;
    std::vector<long long> bad;
    Stmt st(db_,
            "SELECT rowid, code, token_hash, created_ms, last_active_ms, length(CAST(state AS BLOB)), roster, "
            "typeof(code), typeof(token_hash), typeof(created_ms), typeof(last_active_ms) FROM classes");
    while (sqlite3_step(st.s) == SQLITE_ROW) {
        const long long rowid = sqlite3_column_int64(st.s, 0);
        StoredClass c;
        c.code = sqlite3_column_type(st.s, 1) == SQLITE_TEXT ? sql::column_text(st.s, 1) : std::string();
        const std::string who = "class row " + std::to_string(rowid) + " (code \"" + printable_code(c.code) + "\")";
        std::string why;
        if (!valid_class_code(c.code)) why = "the code is not 6 characters of the join-code alphabet";
        else if (sql::column_text(st.s, 8) != "text" || !is_sha256_hex(sql::column_text(st.s, 2)))
            why = "token_hash is not 64 hex digits";
        else if (sql::column_text(st.s, 9) != "integer" || sql::column_text(st.s, 10) != "integer")
            why = "created_ms and last_active_ms must be integers";
        if (!why.empty()) {
            problems.push_back(who + " rejected and deleted: " + why);
            bad.push_back(rowid);
            continue;
        }
        c.token_hash = sql::column_text(st.s, 2);
        c.created_ms = sqlite3_column_int64(st.s, 3);
        c.last_active_ms = sqlite3_column_int64(st.s, 4);
        const long long state_bytes = sqlite3_column_int64(st.s, 5);
        if (state_bytes > static_cast<long long>(max_state_bytes_)) {
            problems.push_back(who + ": saved state of " + std::to_string(state_bytes) + " bytes exceeds " +
                               "--max-class-state-bytes " + std::to_string(max_state_bytes_) + "; the class starts empty");
        } else if (state_bytes > 0) {
            Stmt s2(db_, "SELECT state FROM classes WHERE rowid = ?1");
            sqlite3_bind_int64(s2.s, 1, rowid);
            if (sqlite3_step(s2.s) == SQLITE_ROW) c.state = sql::column_text(s2.s, 0);
        }
        const std::string roster = sql::column_text(st.s, 6);
        try {
            if (roster.size() > max_state_bytes_ || !parse_json_guarded(roster, max_state_bytes_).is_array())
                throw std::runtime_error("not a JSON array");
            c.roster = roster;
        } catch (const std::exception&) {
            problems.push_back(who + ": roster is not a JSON array; the class starts with an empty roster");
        }
        out.push_back(std::move(c));
    }
    for (long long rowid : bad) {
        Stmt del(db_, "DELETE FROM classes WHERE rowid = ?1");
        sqlite3_bind_int64(del.s, 1, rowid);
        sqlite3_step(del.s);
    }
    return out;
}

void ClassStore::insert(const StoredClass& c) {
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        removes_.erase(c.code);
        saves_.erase(c.code);
        rosters_.erase(c.code);
    }
    std::lock_guard<std::mutex> lock(db_mutex_);
    if (!db_) throw std::runtime_error("class store is closed");
    Stmt st(db_, "INSERT OR REPLACE INTO classes (code, token_hash, created_ms, last_active_ms, state, roster) "
                 "VALUES (?1, ?2, ?3, ?4, NULL, ?5)");
    st.text(1, c.code);
    st.text(2, c.token_hash);
    sqlite3_bind_int64(st.s, 3, c.created_ms);
    sqlite3_bind_int64(st.s, 4, c.last_active_ms);
    st.text(5, c.roster);
    if (sqlite3_step(st.s) != SQLITE_DONE) throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db_));
}

void ClassStore::remove(const std::string& code) {
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        saves_.erase(code);
        rosters_.erase(code);
        removes_.insert(code);
    }
    cv_.notify_one();
}

void ClassStore::save_roster(const std::string& code, std::string roster_json) {
    if (roster_json.size() > max_state_bytes_) return;
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        if (removes_.count(code)) return;
        rosters_[code] = std::move(roster_json);
    }
    cv_.notify_one();
}

void ClassStore::queue_op(std::function<void(sqlite3*)> op) {
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        ops_.push_back(std::move(op));
    }
    cv_.notify_one();
}

void ClassStore::save_state(const std::string& code, std::string state_json, long long last_active_ms) {
    if (state_json.size() > max_state_bytes_) state_json.clear();  // too big to keep: the activity only
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        if (removes_.count(code)) return;
        saves_[code] = Save{std::move(state_json), last_active_ms};
    }
    cv_.notify_one();
}

long long ClassStore::count() {
    std::lock_guard<std::mutex> lock(db_mutex_);
    if (!db_) return 0;
    Stmt st(db_, "SELECT COUNT(*) FROM classes");
    return sqlite3_step(st.s) == SQLITE_ROW ? sqlite3_column_int64(st.s, 0) : 0;
}

void ClassStore::writer() {
    for (;;) {
        std::map<std::string, Save> saves;
        std::set<std::string> removes;
        std::map<std::string, std::string> rosters;
        std::map<std::string, long long> dropped;
        std::deque<std::function<void(sqlite3*)>> ops;
        bool stop = false;
        {
            std::unique_lock<std::mutex> lock(queue_mutex_);
            cv_.wait(lock, [this] {
                return stopping_ || !saves_.empty() || !removes_.empty() || !rosters_.empty() || !dropped_.empty() ||
                       !ops_.empty();
            });
            saves.swap(saves_);
            removes.swap(removes_);
            rosters.swap(rosters_);
            dropped.swap(dropped_);
            ops.swap(ops_);
            stop = stopping_;
        }
        std::lock_guard<std::mutex> lock(db_mutex_);
        if (db_) {
            try {
                exec(db_, "BEGIN");
                for (auto& [code, save] : saves) {
                    // UPDATE only: a class whose row is gone (ended meanwhile) is not brought back.
                    Stmt st(db_, save.state.empty()
                                     ? "UPDATE classes SET last_active_ms = MAX(last_active_ms, ?3) WHERE code = ?1"
                                     : "UPDATE classes SET state = ?2, state_ms = ?4, last_active_ms = "
                                       "MAX(last_active_ms, ?3) WHERE code = ?1");
                    st.text(1, code);
                    if (!save.state.empty()) st.text(2, save.state);
                    sqlite3_bind_int64(st.s, 3, save.last_active_ms);
                    if (!save.state.empty()) sqlite3_bind_int64(st.s, 4, now_ms());
                    sqlite3_step(st.s);
                }
                for (const auto& [code, roster] : rosters) {
                    Stmt st(db_, "UPDATE classes SET roster = ?2 WHERE code = ?1");
                    st.text(1, code);
                    st.text(2, roster);
                    sqlite3_step(st.s);
                }
                for (const std::string& code : removes) {
                    Stmt st(db_, "DELETE FROM classes WHERE code = ?1");
                    st.text(1, code);
                    sqlite3_step(st.s);
                }
                for (auto& op : ops) op(db_);
                for (const auto& [code, n] : dropped) {
                    Stmt st(db_, "UPDATE records SET log_dropped = ?2 WHERE code = ?1");
                    st.text(1, code);
                    sqlite3_bind_int64(st.s, 2, n);
                    sqlite3_step(st.s);
                }
                exec(db_, "COMMIT");
            } catch (const std::exception&) {
                sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
            }
        }
        if (stop) {
            std::lock_guard<std::mutex> q(queue_mutex_);
            if (saves_.empty() && removes_.empty() && rosters_.empty() && dropped_.empty() && ops_.empty()) return;
        }
    }
}

}  // namespace hooke::server
