#pragma once
/// Starts the hooke-server binary on free loopback ports (--port 0 --ws-port 0), reads the ports
/// it prints, and stops it with SIGTERM (or SIGKILL for the durability test).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "time_scale.hpp"

namespace hooke::test {

/// A fresh folder under the build tree's test scratch area.
inline std::filesystem::path scratch_dir(const std::string& name) {
    const std::filesystem::path p = std::filesystem::path(HOOKE_TEST_TMP) / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
}

/// The teacher key every test server gets (unless started with `no_teacher_key`).
inline const std::string test_teacher_key = "test-teacher-key-0123";
/// Pass as an argument to start without --teacher-key (the server generates DATA_DIR/teacher-key).
inline const std::string no_teacher_key = "<no-teacher-key>";

class ServerProcess {
public:
    ServerProcess(const std::filesystem::path& data_dir, std::vector<std::string> args = {}) {
        std::vector<std::string> argv = {HOOKE_SERVER_BIN, "--host", "127.0.0.1", "--port", "0", "--ws-port", "0",
                                         "--data-dir", data_dir.string()};
        bool keyed = true;
        for (auto& a : args) {
            if (a == no_teacher_key) keyed = false;
            else argv.push_back(a);
        }
        if (keyed) {
            argv.push_back("--teacher-key");
            argv.push_back(test_teacher_key);
        }
        int out[2];
        if (pipe(out) != 0) throw std::runtime_error("pipe");
        log_path = (data_dir.parent_path() / (data_dir.filename().string() + ".log")).string();
        pid = fork();
        if (pid == 0) {
            dup2(out[1], 1);
            const int err = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
            if (err >= 0) dup2(err, 2);
            close(out[0]);
            std::vector<char*> cargv;
            for (auto& a : argv) cargv.push_back(a.data());
            cargv.push_back(nullptr);
            execv(cargv[0], cargv.data());
            _exit(127);
        }
        close(out[1]);
        std::string line;
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(15.0 * time_scale());
        while (line.find('\n') == std::string::npos && std::chrono::steady_clock::now() < end) {
            pollfd p{out[0], POLLIN, 0};
            if (poll(&p, 1, 200) > 0) {
                char buf[512];
                const ssize_t n = ::read(out[0], buf, sizeof buf);
                if (n <= 0) break;
                line.append(buf, static_cast<std::size_t>(n));
            }
        }
        // A generated teacher key is printed on the next line.
        const auto end2 = std::chrono::steady_clock::now() + std::chrono::milliseconds(keyed ? 0 : 2000);
        while (!keyed && line.find("teacher key") == std::string::npos && std::chrono::steady_clock::now() < end2) {
            pollfd p{out[0], POLLIN, 0};
            if (poll(&p, 1, 100) > 0) {
                char buf[512];
                const ssize_t n = ::read(out[0], buf, sizeof buf);
                if (n <= 0) break;
                line.append(buf, static_cast<std::size_t>(n));
            }
        }
        stdout_text = line;
        close(out[0]);
        // "hooke-server: http://127.0.0.1:PORT/ (WebSocket ws://127.0.0.1:PORT/ws)"
        const auto h = line.find("http://127.0.0.1:");
        const auto w = line.find("ws://127.0.0.1:");
        if (h == std::string::npos || w == std::string::npos) {
            kill_now();
            throw std::runtime_error("hooke-server did not start: " + line);
        }
        http_port = std::stoi(line.substr(h + 17));
        ws_port = std::stoi(line.substr(w + 15));
    }
    ~ServerProcess() {
        if (pid > 0) kill_now();
    }
    /// SIGTERM and wait; returns the exit status (or -1 if it did not exit within 10 s).
    int stop() {
        if (pid <= 0) return -1;
        ::kill(pid, SIGTERM);
        return wait_exit(10.0 * time_scale());
    }
    /// SIGKILL: the process gets no chance to flush anything.
    void kill_now() {
        if (pid <= 0) return;
        ::kill(pid, SIGKILL);
        wait_exit(10.0);
    }

    pid_t pid = -1;
    int http_port = 0;
    int ws_port = 0;
    std::string log_path;
    std::string stdout_text;  ///< what it printed at start (ports, a generated teacher key)

private:
    int wait_exit(double timeout_s) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
        int status = 0;
        while (std::chrono::steady_clock::now() < end) {
            const pid_t r = waitpid(pid, &status, WNOHANG);
            if (r == pid) {
                pid = -1;
                return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            }
            usleep(10000);
        }
        ::kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        pid = -1;
        return -1;
    }
};

}  // namespace hooke::test
