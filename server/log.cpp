#include "log.hpp"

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
}  // namespace

void set_log_enabled(bool enabled) { g_enabled = enabled; }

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
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
}

}  // namespace hooke::server
