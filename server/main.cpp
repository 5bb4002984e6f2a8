// hooke-server: HTTP (cpp-httplib) and WebSocket (Beast) listeners in one process.
// SIGINT/SIGTERM: sessions closed (going away), HTTP stopped, the database checkpointed and closed.
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "class_store.hpp"
#include "classes.hpp"
#include "handins.hpp"
#include "http_api.hpp"
#include "http_front.hpp"
#include "install_paths.hpp"
#include "secure_random.hpp"
#include "lessons.hpp"
#include "log.hpp"
#include "metrics.hpp"
#include "options.hpp"
#include "scene_store.hpp"
#include "session_hub.hpp"
#include "ws_server.hpp"

using namespace hooke::server;

namespace {
/// The teacher key: --teacher-key, else DATA_DIR/teacher-key, else a new random one written there
/// (mode 0600, created exclusively) and printed once. Sets `generated` when it was just created.
std::string resolve_teacher_key(const Options& opt, bool& generated) {
    generated = false;
    if (!opt.teacher_key.empty()) return opt.teacher_key;
    const std::filesystem::path path = std::filesystem::path(opt.data_dir) / "teacher-key";
    std::filesystem::create_directories(opt.data_dir);
    if (std::filesystem::exists(path)) {
        std::ifstream in(path);
        std::string key;
        std::getline(in, key);
        while (!key.empty() && (key.back() == '\r' || key.back() == ' ')) key.pop_back();
        if (key.size() < 8) throw std::runtime_error(path.string() + ": teacher key shorter than 8 characters");
        return key;
    }
    const std::string key = random_hex(16);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) throw std::runtime_error("cannot create " + path.string());
    const std::string line = key + "\n";
    const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
    ::fchmod(fd, 0600);
    ::close(fd);
    if (!ok) throw std::runtime_error("cannot write " + path.string());
    generated = true;
    return key;
}
/// The classes of the class store back in the registry and the hub (at their saved state); then
/// the registry's hooks keep the store up to date. Expired and rejected rows are deleted.
void restore_classes(ClassStore& store, ClassRegistry& classes, SessionHub& hub, ClassRecords& records,
                     const Options& opt) {
    std::vector<std::string> problems;
    // Hand-ins and activity logs first (they outlive their class by --retention-days).
    for (const StoredRecords& r : store.load_records(problems, opt.max_handins, 10000)) {
        const std::string why = records.restore(r);
        if (!why.empty()) problems.push_back("records of class " + r.code + ": " + why);
    }
    records.set_store(&store);
    records.purge(std::chrono::system_clock::now());
    const std::vector<StoredClass> rows = store.load_all(problems);
    for (const auto& p : problems) log_line("classes", p);
    for (const StoredClass& c : rows) {
        if (!classes.restore(c.code, c.token_hash, c.created_ms, c.last_active_ms)) {
            store.remove(c.code);
            records.close(c.code);
            log_line("classes", "class " + c.code + " ended while the server was down (expired, or over --max-classes); deleted");
            continue;
        }
        std::string why = hub.restore_class(c.code, c.state);
        const std::string roster_why = hub.restore_roster(c.code, c.roster);
        if (!roster_why.empty()) why += (why.empty() ? "" : "; ") + roster_why;
        log_line("classes", "class " + c.code + " restored" + (why.empty() ? std::string() : ": " + why));
    }
    classes.set_hooks(
        [&store](const ClassRecord& r) { store.insert(StoredClass{r.code, r.token_hash, r.created_ms, r.created_ms, "", "[]"}); },
        [&store](const std::string& code) { store.remove(code); });
    hub.set_class_store(&store);
}
}  // namespace

int main(int argc, char** argv) {
    Options opt;
    std::string paths_note;
    try {
        bool help = false;
        opt = parse_options(argc, argv, help);
        if (help) {
            std::cout << usage();
            return 0;
        }
        paths_note = apply_default_paths(opt, argv[0]);
    } catch (const std::exception& e) {
        std::cerr << "hooke-server: " << e.what() << "\n";
        return 2;
    }
    set_log_enabled(true);
    if (!paths_note.empty()) log_line("server", paths_note);

    // Block the signals in every thread; the main thread waits for them with sigwait.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    signal(SIGPIPE, SIG_IGN);

    try {
        if (!opt.web_root.empty() && !std::filesystem::is_directory(opt.web_root))
            throw std::runtime_error("--web-root: not a folder: " + opt.web_root);
        SceneStore store(opt.data_dir);
        LessonLibrary lessons(opt.lessons_dir);
        {
            std::vector<hooke::LessonError> bad;
            lessons.list(&bad);
            for (const auto& e : bad) log_line("lessons", std::string("left out: ") + e.what());
        }
        bool key_generated = false;
        opt.teacher_key = resolve_teacher_key(opt, key_generated);
        // Classes persist in DATA_DIR/classes.db; without it (it cannot be created) they live in memory.
        std::unique_ptr<ClassStore> class_store;
        try {
            std::string note;
            class_store = std::make_unique<ClassStore>(opt.data_dir, opt.max_class_state_bytes, &note);
            if (!note.empty()) log_line("classes", note);
        } catch (const std::exception& e) {
            log_line("classes", std::string("classes are not persisted: ") + e.what());
        }
        ClassRegistry classes(opt.max_classes, opt.class_hours, opt.class_idle_minutes);
        Metrics metrics;
        ClassRecords records(opt.retention_days, opt.max_handins, 10000, opt.class_hours);
        SessionHub hub(opt, lessons, classes, metrics);
        hub.set_records(&records);
        if (class_store) restore_classes(*class_store, classes, hub, records, opt);
        WsServer ws(opt, hub, metrics);
        HttpApi http(opt, lessons, store, classes, metrics);
        http.set_records(&records);
        HttpFront front(opt, metrics);
        const int ws_port = ws.bind();
        http.set_ws_port(ws_port);
        const int api_port = http.bind();
        const int http_port = front.bind();

        std::thread ws_thread([&] { ws.serve(); });
        std::thread http_thread([&] { http.serve(); });
        std::thread front_thread([&] { front.serve(api_port); });
        const std::string shown_host = opt.host == "0.0.0.0" ? "localhost" : opt.host;
        log_line("server", "listening http=" + opt.host + ":" + std::to_string(http_port) + " ws=" + opt.host + ":" +
                               std::to_string(ws_port) + " lessons=" + opt.lessons_dir +
                               " web=" + (opt.web_root.empty() ? std::string("none") : opt.web_root) + " db=" + store.path());
        std::printf("hooke-server: http://%s:%d/ (WebSocket ws://%s:%d/ws)\n", shown_host.c_str(), http_port,
                    shown_host.c_str(), ws_port);
        if (key_generated)
            std::printf("hooke-server: teacher key %s (needed for \"Host class\"; kept in %s/teacher-key)\n",
                        opt.teacher_key.c_str(), opt.data_dir.c_str());
        std::fflush(stdout);

        int sig = 0;
        sigwait(&signals, &sig);
        log_line("server", std::string("signal ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + ": shutting down");
        front.stop();
        ws.stop();
        http.stop();
        front_thread.join();
        ws_thread.join();
        http_thread.join();
        store.close();
        if (class_store) class_store->close();
        log_line("server", "shutdown complete");
    } catch (const std::exception& e) {
        log_line("server", std::string("fatal: ") + e.what());
        return 1;
    }
    return 0;
}
