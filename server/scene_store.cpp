#include "scene_store.hpp"

#include <sqlite3.h>

#include "sqlite_util.hpp"

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "secure_random.hpp"

namespace hooke::server {

using sql::exec;
using sql::Stmt;

SceneStore::SceneStore(const std::string& data_dir) {
    std::filesystem::create_directories(data_dir);
    path_ = (std::filesystem::path(data_dir) / "scenes.db").string();
    if (sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
        std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
        sqlite3_close(db_);
        db_ = nullptr;
        throw std::runtime_error("cannot open " + path_ + ": " + msg);
    }
    sqlite3_busy_timeout(db_, 5000);
    exec(db_, "PRAGMA journal_mode=WAL");
    // FULL: the WAL is fsynced at every commit, so an acknowledged save survives power loss too.
    exec(db_, "PRAGMA synchronous=FULL");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS scenes (id TEXT PRIMARY KEY, created_ms INTEGER NOT NULL, "
         "json TEXT NOT NULL)");
}

SceneStore::~SceneStore() { close(); }

void SceneStore::close() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!db_) return;
    sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
    sqlite3_close(db_);
    db_ = nullptr;
}

std::string SceneStore::save(const std::string& scene_json) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!db_) throw std::runtime_error("scene store is closed");
    const long long now = std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
    for (int attempt = 0; attempt < 8; ++attempt) {
        const std::string id = random_code(8, "abcdefghijkmnpqrstuvwxyz23456789");
        Stmt st(db_, "INSERT INTO scenes (id, created_ms, json) VALUES (?1, ?2, ?3)");
        sqlite3_bind_text(st.s, 1, id.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(st.s, 2, now);
        sqlite3_bind_text(st.s, 3, scene_json.data(), static_cast<int>(scene_json.size()), SQLITE_TRANSIENT);
        const int rc = sqlite3_step(st.s);
        if (rc == SQLITE_DONE) return id;
        if (rc != SQLITE_CONSTRAINT) throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db_));
    }
    throw std::runtime_error("could not find a free scene id");
}

std::optional<std::string> SceneStore::load(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!db_) return std::nullopt;
    Stmt st(db_, "SELECT json FROM scenes WHERE id = ?1");
    sqlite3_bind_text(st.s, 1, id.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.s) != SQLITE_ROW) return std::nullopt;
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(st.s, 0));
    return std::string(text ? text : "", static_cast<std::size_t>(sqlite3_column_bytes(st.s, 0)));
}

long long SceneStore::count() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!db_) return 0;
    Stmt st(db_, "SELECT COUNT(*) FROM scenes");
    return sqlite3_step(st.s) == SQLITE_ROW ? sqlite3_column_int64(st.s, 0) : 0;
}

}  // namespace hooke::server
