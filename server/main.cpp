// hooke-server: HTTP (cpp-httplib) and WebSocket (Beast) listeners in one process.
// SIGINT/SIGTERM: sessions closed (going away), HTTP stopped, the database checkpointed and closed.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "classes.hpp"
#include "http_api.hpp"
#include "install_paths.hpp"
#include "lessons.hpp"
#include "log.hpp"
#include "metrics.hpp"
#include "options.hpp"
#include "scene_store.hpp"
#include "session_hub.hpp"
#include "ws_server.hpp"

using namespace hooke::server;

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
        ClassRegistry classes(opt.max_classes, opt.class_hours);
        Metrics metrics;
        SessionHub hub(opt, lessons, classes, metrics);
        WsServer ws(opt, hub, metrics);
        HttpApi http(opt, lessons, store, classes, metrics);
        const int ws_port = ws.bind();
        http.set_ws_port(ws_port);
        const int http_port = http.bind();

        std::thread ws_thread([&] { ws.serve(); });
        std::thread http_thread([&] { http.serve(); });
        const std::string shown_host = opt.host == "0.0.0.0" ? "localhost" : opt.host;
        log_line("server", "listening http=" + opt.host + ":" + std::to_string(http_port) + " ws=" + opt.host + ":" +
                               std::to_string(ws_port) + " lessons=" + opt.lessons_dir +
                               " web=" + (opt.web_root.empty() ? std::string("none") : opt.web_root) + " db=" + store.path());
        std::printf("hooke-server: http://%s:%d/ (WebSocket ws://%s:%d/ws)\n", shown_host.c_str(), http_port,
                    shown_host.c_str(), ws_port);
        std::fflush(stdout);

        int sig = 0;
        sigwait(&signals, &sig);
        log_line("server", std::string("signal ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + ": shutting down");
        ws.stop();
        http.stop();
        ws_thread.join();
        http_thread.join();
        store.close();
        log_line("server", "shutdown complete");
    } catch (const std::exception& e) {
        log_line("server", std::string("fatal: ") + e.what());
        return 1;
    }
    return 0;
}
