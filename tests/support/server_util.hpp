#pragma once
/// Helpers shared by the server tests: scenes from the core's generators, a raw HTTP request
/// (so traversal targets reach the server unnormalised), file helpers.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hooke/generators.hpp"
#include "hooke/scene.hpp"

namespace hooke::test {

/// PHYSICS.md 5: the cube pendulum (8 corners, k = 1e5, c = 10, dt = 5e-4).
inline std::string cube_scene() { return scene_to_json_text(make_cube(CubeParams{})); }
/// PHYSICS.md 5: the top (k = 1e6, omega = 100 rad/s, tilt 30 deg, dt = 2.5e-4).
inline std::string top_scene() { return scene_to_json_text(make_top(TopParams{})); }

inline void write_file(const std::filesystem::path& p, const std::string& text) {
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}
inline std::string read_file(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Send `request` verbatim to 127.0.0.1:port and return the whole response (or what came before the
/// server was silent for `timeout_s`).
inline std::string raw_http(int port, const std::string& request, long timeout_s = 5) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        close(fd);
        return {};
    }
    std::size_t sent = 0;
    while (sent < request.size()) {
        const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, 0);
        if (n <= 0) break;
        sent += static_cast<std::size_t>(n);
    }
    timeval tv{timeout_s, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out;
    char buf[4096];
    for (;;) {
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        out.append(buf, static_cast<std::size_t>(n));
    }
    close(fd);
    return out;
}

/// Status code of a raw response ("HTTP/1.1 403 Forbidden" -> 403), 0 if none.
inline int raw_status(const std::string& response) {
    if (response.rfind("HTTP/1.", 0) != 0 || response.size() < 12) return 0;
    return std::stoi(response.substr(9, 3));
}

}  // namespace hooke::test
