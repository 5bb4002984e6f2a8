#include "log.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <string>

namespace hooke::server {

namespace {
std::mutex g_mutex;
std::atomic<bool> g_enabled{true};
// At most this many lines per second; the rest are counted and reported once the second is over,
// so a client flooding requests cannot flood the disk.
constexpr int max_lines_per_s = 100;
long long g_second = 0;
int g_lines = 0;
long long g_suppressed = 0;
}  // namespace

void set_log_enabled(bool enabled) { g_enabled = enabled; }

void lower_thread_priority() {
    thread_local bool lowered = false;
    if (lowered) return;
    lowered = true;
    // Linux: a thread id given to setpriority names that thread only.
    (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
}

void log_line(std::string_view kind, std::string_view text) {
    if (!g_enabled) return;
    using namespace std::chrono;
    const auto now = system_clock::now();
    const std::time_t secs = system_clock::to_time_t(now);
    const long ms = static_cast<long>(duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", tm.tm_year + 1900, tm.tm_mon + 1,
                  tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
    std::string line;
    line.reserve(text.size() + 64);
    line += stamp;
    line += ' ';
    line += kind;
    line += ' ';
    // One event, one line: control characters from client input are escaped.
    for (char ch : text) {
        if (ch == '\n' || ch == '\r' || (static_cast<unsigned char>(ch) < 0x20 && ch != '\t')) line += '?';
        else line += ch;
    }
    line += '\n';
    std::lock_guard<std::mutex> lock(g_mutex);
    const long long second = static_cast<long long>(secs);
    if (second != g_second) {
        if (g_suppressed > 0) {
            const std::string note = std::string(stamp) + " log " + std::to_string(g_suppressed) +
                                     " lines suppressed (more than " + std::to_string(max_lines_per_s) + " per second)\n";
            std::fwrite(note.data(), 1, note.size(), stderr);
        }
        g_second = second;
        g_lines = 0;
        g_suppressed = 0;
    }
    if (++g_lines > max_lines_per_s) {
        ++g_suppressed;
        return;
    }
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
}

}  // namespace hooke::server
