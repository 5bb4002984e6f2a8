// hooke-server's command line (server/options.cpp): every option keeps its name and meaning,
// --key=value works, unknown options and bad values are errors that name the option.
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "options.hpp"

using hooke::server::Options;
using hooke::server::parse_options;

namespace {

Options parse(std::vector<std::string> args, bool* help = nullptr) {
    args.insert(args.begin(), "hooke-server");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    bool h = false;
    Options o = parse_options(int(args.size()), argv.data(), h);
    if (help) *help = h;
    return o;
}

std::string error_of(std::vector<std::string> args) {
    try {
        parse(std::move(args));
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "(accepted)";
}

}  // namespace

TEST_CASE("server options: --key value and --key=value, repeatable ones, flags, defaults") {
    const Options d = parse({});
    CHECK(d.host == "127.0.0.1");
    CHECK(d.port == 8080);
    CHECK(d.ws_port == 8081);
    CHECK(d.max_sessions == 64);
    CHECK_FALSE(d.quiet);
    const Options o = parse({"--host", "0.0.0.0", "--port=0", "--ws-port", "9001", "--quiet", "--allow-origin", "a",
                             "--allow-origin=b", "--max-run-work", "1e6", "--server-name", "x.example"});
    CHECK(o.host == "0.0.0.0");
    CHECK(o.port == 0);
    CHECK(o.ws_port == 9001);
    CHECK(o.quiet);
    CHECK(o.allow_origins == std::vector<std::string>{"a", "b"});
    CHECK(o.server_names == std::vector<std::string>{"x.example"});
    CHECK(o.max_run_work == 1e6);
    // scripts/run.sh puts the caller's options after its own: the last value counts
    CHECK(parse({"--port", "8080", "--port", "9000"}).port == 9000);
    bool help = false;
    parse({"--help"}, &help);
    CHECK(help);
}

TEST_CASE("server options: unknown options, stray arguments, missing and bad values name the option") {
    CHECK(error_of({"--bogus", "1"}) == "unknown option \"--bogus\" (see --help)");
    CHECK(error_of({"--bogus=1"}) == "unknown option \"--bogus\" (see --help)");
    CHECK(error_of({"stray"}) == "unexpected argument \"stray\"");
    CHECK(error_of({"--port"}) == "--port: missing value");
    CHECK(error_of({"--port=abc"}).rfind("--port: expected a number in [0", 0) == 0);
    CHECK(error_of({"--port", "70000"}).rfind("--port: expected a number in [0", 0) == 0);
    CHECK(error_of({"--max-sessions", "0"}) == "--max-sessions: must be at least 1");
    CHECK(error_of({"--teacher-key", "short"}) == "--teacher-key: must be at least 8 characters");
}
