#pragma once
/// Saved scenes in SQLite (data-dir/scenes.db), WAL journal with synchronous=FULL: a scene is
/// acknowledged only after its transaction is durable, so it survives a restart and kill -9.
#include <mutex>
#include <optional>
#include <string>

struct sqlite3;

namespace hooke::server {

class SceneStore {
public:
    /// Opens (creating the folder and schema). Throws std::runtime_error with SQLite's message.
    explicit SceneStore(const std::string& data_dir);
    ~SceneStore();
    SceneStore(const SceneStore&) = delete;
    SceneStore& operator=(const SceneStore&) = delete;

    /// Stores the scene text; returns its new short id (8 characters [a-z0-9]).
    std::string save(const std::string& scene_json);
    /// The stored text, or nullopt.
    std::optional<std::string> load(const std::string& id);
    /// Number of stored scenes.
    long long count();
    /// Checkpoint the WAL and close (also done by the destructor).
    void close();
    const std::string& path() const { return path_; }

private:
    std::mutex mutex_;
    sqlite3* db_ = nullptr;
    std::string path_;
};

}  // namespace hooke::server
