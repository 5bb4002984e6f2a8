// The hooke CLI as a user runs it: exit codes, CSV columns, JSON keys, one-line errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/scenes.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
    int code;
    std::string out, err;
};

std::string cli() {
    const char* env = std::getenv("HOOKE_CLI");
    REQUIRE_MESSAGE(env != nullptr, "HOOKE_CLI must point at the hooke binary (ctest sets it)");
    return env;
}

fs::path scratch() {
    static const fs::path dir = [] {
        fs::path p = fs::temp_directory_path() / ("hooke-cli-test-" + std::to_string(::getpid()));
        fs::create_directories(p);
        return p;
    }();
    return dir;
}

Result run(const std::string& args) {
    const fs::path out = scratch() / "out.txt", err = scratch() / "err.txt";
    const std::string cmd = cli() + " " + args + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, hooke::test::read_text(out.string()), hooke::test::read_text(err.string())};
}

std::string lesson(const char* id) { return hooke::test::source_dir() + "/lessons/" + id + "/scene.json"; }

fs::path write(const char* name, const std::string& text) {
    const fs::path p = scratch() / name;
    std::ofstream(p) << text;
    return p;
}

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_CASE("hooke run: the CSV header, rows every S, tracked particles") {
    const Result r = run("run " + lesson("02-top") + " --duration 0.1 --every 0.01 --track p --track v");
    REQUIRE(r.code == 0);
    const std::string header = r.out.substr(0, r.out.find('\n'));
    CHECK(header == "t,kinetic,spring,gravity,contact,dissipated,total,px,py,pz,Lx,Ly,Lz,comx,comy,comz,max_strain,"
                    "x_p,y_p,z_p,x_v,y_v,z_v");
    CHECK(lines(r.out) == 1 + 11);  // header, t = 0, then 10 samples
}

TEST_CASE("hooke run on the stability lesson: exit 3, the advisor's message, rows up to the last good state") {
    const Result r = run("run " + lesson("08-stability") + " --duration 0.05 --every 0.001");
    CHECK(r.code == 3);
    CHECK(r.err.find("exceeds RK4's limit 2.83; stable for dt <= 2.96e-04") != std::string::npos);
    CHECK(r.out.find("nan") == std::string::npos);
    CHECK(r.out.find("inf") == std::string::npos);
    CHECK(lines(r.out) > 3);
    // the same scene with the advised dt runs to the end
    CHECK(run("run " + lesson("08-stability") + " --duration 0.05 --dt 2.5e-4").code == 0);
}

TEST_CASE("hooke info --json has the documented keys and the advisor's numbers") {
    const Result r = run("info " + lesson("01-cube-pendulum") + " --json");
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["particles"] == 8);
    CHECK(j["springs"] == 28);
    CHECK(j["omega_max"].get<double>() == doctest::Approx(2444).epsilon(1e-3));
    CHECK(j["stable_dt"]["rk4"].get<double>() == doctest::Approx(1.21e-3).epsilon(0.01));
    CHECK(j["stable_dt"].contains("verlet"));
    CHECK(j["force_terms"].size() == 3);  // springs, spring_damping, gravity: no plane code
    CHECK(run("info " + lesson("02-top")).out.find("omega_max") != std::string::npos);
}

TEST_CASE("hooke validate: exit 0, or 2 with one error per line") {
    CHECK(run("validate " + lesson("02-top")).code == 0);
    const fs::path bad = write("bad.json", R"({"particles": [{"id": "a", "x": [0,0,0], "m": -1}, {"id": "a", "x": [1,0,0]}],
        "springs": [{"a": 0, "b": 1, "k": -5}]})");
    const Result r = run("validate " + bad.string());
    CHECK(r.code == 2);
    CHECK(r.err.find("/particles/0/m: must be > 0, got -1\n") != std::string::npos);
    CHECK(r.err.find("/particles/1/id: duplicate id 'a'\n") != std::string::npos);
    CHECK(r.err.find("/springs/0/k: must be > 0, got -5\n") != std::string::npos);
    CHECK(lines(r.err) == 3);
}

TEST_CASE("hooke generate produces valid scenes; hash is deterministic") {
    for (const char* kind : {"cube", "top", "irregular", "rope"}) {
        const Result g = run(std::string("generate ") + kind);
        REQUIRE(g.code == 0);
        const fs::path p = write("gen.json", g.out);
        CHECK(run("validate " + p.string()).code == 0);
    }
    const Result a = run("hash " + lesson("01-cube-pendulum") + " --steps 500");
    const Result b = run("hash " + lesson("01-cube-pendulum") + " --steps 500");
    REQUIRE(a.code == 0);
    CHECK(a.out == b.out);
    CHECK(a.out.size() == 17);
    CHECK(run("generate top --n 2").code == 2);
    CHECK(run("generate top --k -1").err.find("--k must be > 0") != std::string::npos);
}

TEST_CASE("bad arguments and unreadable files: one clear line, non-zero exit, no crash") {
    const std::array<std::pair<const char*, const char*>, 9> cases = {{
        {"", "usage"},
        {"fly", "unknown command 'fly'"},
        {"run /no/such/file.json", "cannot read /no/such/file.json"},
        {"run SCENE --dt abc", "--dt expects a number > 0, got 'abc'"},
        {"run SCENE --integrator leapfrog", "unknown integrator 'leapfrog'"},
        {"run SCENE --track nobody", "no particle with id 'nobody'"},
        {"run SCENE --bogus 1", "unknown option --bogus"},
        {"hash SCENE", "--steps N is required"},
        {"generate blob", "unknown kind 'blob'"},
    }};
    const fs::path notjson = write("notjson.json", "{ this is not json");
    for (const auto& [args, message] : cases) {
        std::string a = args;
        if (auto pos = a.find("SCENE"); pos != std::string::npos) a.replace(pos, 5, lesson("01-cube-pendulum"));
        CAPTURE(a);
        const Result r = run(a);
        CHECK(r.code != 0);
        CHECK(r.code != -1);
        CHECK(r.err.find(message) != std::string::npos);
    }
    const Result r = run("run " + notjson.string());
    CHECK(r.code == 2);
    CHECK(r.err.find("not valid JSON") != std::string::npos);
    CHECK(lines(r.err) == 1);
}

TEST_CASE("hooke expected checks every lesson against its golden file") {
    const Result r = run("expected " + hooke::test::source_dir() + "/lessons/01-cube-pendulum");
    CHECK(r.code == 0);
    CHECK(r.out.find("matches expected.json") != std::string::npos);
}

TEST_CASE("hooke lessons: a row per observable of every lesson, in course order, every row within tolerance") {
    const std::string dir = hooke::test::source_dir() + "/lessons";
    const Result r = run("lessons");
    CHECK(r.code == 0);
    CHECK(r.out.find("OUTSIDE") == std::string::npos);
    CHECK(r.out.find("GOLDEN MISMATCH") == std::string::npos);
    std::istringstream in(r.out);
    std::string line, last_id;
    std::vector<std::string> order;
    int rows = 0, ok = 0;
    while (std::getline(in, line)) {
        const std::string id = line.substr(0, line.find(' '));
        if (id == "lesson" || id.empty()) continue;  // header
        if (line.find(" status: ") != std::string::npos) continue;
        ++rows;
        if (line.find(" ok ") != std::string::npos) ++ok;
        if (id != last_id) order.push_back(id);
        last_id = id;
    }
    int expected_rows = 0, with_theory = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (!fs::exists(e.path() / "expected.json")) continue;
        const auto obs = nlohmann::json::parse(hooke::test::read_text((e.path() / "expected.json").string()))["observables"];
        expected_rows += int(obs.size());
        for (const auto& o : obs)
            if (o.contains("theory")) ++with_theory;
    }
    CHECK(rows == expected_rows);
    CHECK(ok == with_theory);  // each theory row has a tolerance, and is within it
    // course order: the topics of lesson.json, oscillations first (the cube before the top)
    const auto at = [&](const char* id) { return std::find(order.begin(), order.end(), id) - order.begin(); };
    CHECK(at("01-cube-pendulum") < at("08-stability"));
    CHECK(at("08-stability") < at("02-top"));
    CHECK(at("06-free-top") < at("05-irregular-object"));
    // the course lessons open their topics: the mass on a spring before the cube, Euler before
    // stability, the block on an incline before the irregular object
    CHECK(at("09-mass-on-a-spring") < at("10-pendulum"));
    CHECK(at("10-pendulum") < at("01-cube-pendulum"));
    CHECK(at("11-euler-gains-energy") < at("08-stability"));
    CHECK(at("13-tennis-racket") < at("14-block-on-incline"));
    CHECK(at("14-block-on-incline") < at("05-irregular-object"));
    CHECK(order.size() == 14);
}

TEST_CASE("hooke generate --lesson makes the lesson's scene.json; a bad lesson.json is named with its field") {
    const std::string dir = hooke::test::source_dir() + "/lessons/02-top";
    const Result g = run("generate --lesson " + dir);
    REQUIRE(g.code == 0);
    CHECK(g.out == hooke::test::read_text(dir + "/scene.json"));
    const fs::path bad = scratch() / "lessons" / "01-bad";
    fs::create_directories(bad);
    std::ofstream(bad / "lesson.json") << R"({"id": "01-bad", "title": "Bad", "topic": "optics"})";
    const Result r = run("generate --lesson " + bad.string());
    CHECK(r.code == 2);
    CHECK(r.err.find("lesson.json: /topic: \"optics\" is not one of") != std::string::npos);
    CHECK(lines(r.err) == 1);
    const Result l = run("lessons --dir " + (scratch() / "lessons").string());
    CHECK(l.code == 2);
    CHECK(l.err.find("01-bad/lesson.json: /topic") != std::string::npos);
    CHECK(run("lessons --only 99-none").code == 2);
}

TEST_CASE("--threads and --force-path change nothing but speed: same hash on a lattice above the thread threshold") {
    const Result g = run("generate cube --lattice 12 --k 100 --c 0.01 --dt 1e-4");
    REQUIRE(g.code == 0);
    const fs::path p = write("lattice12.json", g.out);  // 25,428 springs: threaded unless --threads 1
    const Result ref = run("hash " + p.string() + " --steps 20 --threads 1 --force-path scalar");
    REQUIRE(ref.code == 0);
    CHECK(ref.out.size() == 17);
    for (const char* opts : {"--threads 2", "--threads 3 --force-path sse2", "--threads auto", "--force-path auto"}) {
        CAPTURE(opts);
        const Result r = run("hash " + p.string() + " --steps 20 " + opts);
        CHECK(r.code == 0);
        CHECK(r.out == ref.out);
    }
    const Result lesson_hash = run("--threads 2 hash " + lesson("01-cube-pendulum") + " --steps 500");
    CHECK(lesson_hash.code == 0);
    CHECK(lesson_hash.out == run("hash " + lesson("01-cube-pendulum") + " --steps 500").out);
    const Result bad = run("hash " + p.string() + " --steps 5 --threads 0");
    CHECK(bad.code == 2);
    CHECK(bad.err.find("--threads: expected a thread count from 1 to 256 or 'auto', got '0'") != std::string::npos);
    const Result bad_path = run("hash " + p.string() + " --steps 5 --force-path neon");
    CHECK(bad_path.code == 2);
    CHECK(bad_path.err.find("--force-path: 'neon' is not available here") != std::string::npos);
    CHECK(run("hash " + p.string() + " --steps 5 --threads").err.find("--threads: missing value") != std::string::npos);
}

TEST_CASE("every command takes --help, --key=value, and names an unknown option") {
    const std::string cube = lesson("01-cube-pendulum");
    const Result help = run("run --help");
    CHECK(help.code == 0);
    CHECK(help.out.find("usage: hooke run SCENE [--integrator NAME | --accuracy TARGET [--measure position|observable] [--horizon T]]") != std::string::npos);
    const Result rigid_help = run("run " + cube + " --rigid --help");
    CHECK(rigid_help.code == 0);
    CHECK(rigid_help.out.find("usage: hooke run SCENE --rigid") != std::string::npos);
    CHECK(run("generate --help").out.find("--radius") != std::string::npos);
    // the run's usage on a run error, the rigid reference's on a rigid error
    const Result bad_run = run("run " + cube + " --every 0");
    CHECK(bad_run.code == 2);
    CHECK(bad_run.err.find("(usage: hooke run SCENE [--integrator NAME | --accuracy TARGET [--measure position|observable] [--horizon T]]") != std::string::npos);
    const Result bad_rigid = run("run " + cube + " --rigid --integrator rk4");
    CHECK(bad_rigid.code == 2);
    CHECK(bad_rigid.err.find("unknown option --integrator") != std::string::npos);
    CHECK(bad_rigid.err.find("(usage: hooke run SCENE --rigid") != std::string::npos);
    // --key=value is --key value
    const Result eq = run("hash " + cube + " --steps=10 --dt=0.0005");
    const Result sp = run("hash " + cube + " --steps 10 --dt 0.0005");
    CHECK(eq.code == 0);
    CHECK(eq.out == sp.out);
    // commands without value options no longer accept any
    for (const std::string& a : {"info " + cube + " --bogus", "validate " + cube + " --bogus=1",
                                 "expected " + hooke::test::source_dir() + "/lessons/01-cube-pendulum --bogus"}) {
        CAPTURE(a);
        const Result r = run(a);
        CHECK(r.code == 2);
        CHECK(r.err.find("unknown option --bogus") != std::string::npos);
    }
    const Result twice = run("hash " + cube + " --steps 1 --steps 2");
    CHECK(twice.code == 2);
    CHECK(twice.err.find("--steps given twice") != std::string::npos);
    const Result missing = run("hash " + cube + " --steps");
    CHECK(missing.code == 2);
    CHECK(missing.err.find("--steps: missing value") != std::string::npos);
    const Result unknown_param = run("generate top --bogus 1");
    CHECK(unknown_param.code == 2);
    CHECK(unknown_param.err.find("unknown option --bogus (top takes --mass") != std::string::npos);
    CHECK(run("generate top --tilt -5").code == 0);  // a negative value is a value, not an option
}

TEST_CASE("hooke run --integrator rattle works on a lesson and reports its projections; hooke info notes the ignored dashpots") {
    const Result r = run("run " + lesson("01-cube-pendulum") + " --integrator rattle --dt 1e-2 --duration 0.5 --every 0.1");
    REQUIRE(r.code == 0);
    CHECK(lines(r.out) == 1 + 6);  // header, t = 0, then 5 samples
    // "rattle: 50 steps, N projection sweeps per step, max constraint residual R" with R <= tol 1e-12
    const auto at = r.err.find("max constraint residual ");
    REQUIRE(at != std::string::npos);
    CHECK(r.err.find("rattle: 50 steps") != std::string::npos);
    CHECK(std::stod(r.err.substr(at + 24)) <= 1e-12);
    const Result i = run("info " + lesson("01-cube-pendulum"));
    REQUIRE(i.code == 0);
    CHECK(i.out.find("28 of 28 springs rigid") != std::string::npos);
    CHECK(i.out.find("28 of the springs made constraints have dashpots (c > 0)") != std::string::npos);
    CHECK(i.out.find("not the rigid springs' omega_max = 2444 rad/s") != std::string::npos);
    // A projection that cannot converge: exit 3 and the reason on stderr.
    const Result bad = run("run " + write("rattle-bad.json", R"({"particles": [{"id": "a", "x": [0,0,0], "pinned": true},
        {"id": "b", "x": [1,0,0], "v": [0, 300, 0]}, {"id": "c", "x": [1,1,0], "v": [0, 0, 300]}],
        "springs": [{"a": "a", "b": "b", "k": 1e5}, {"a": "b", "b": "c", "k": 1e5}, {"a": "a", "b": "c", "k": 1e5}],
        "integrator": {"name": "rattle", "dt": 0.01}})").string() + " --duration 0.1");
    CHECK(bad.code == 3);
    CHECK(bad.err.find("rattle: SHAKE projection stopped") != std::string::npos);
}

TEST_CASE("hooke info --accuracy T --measure observable: the dial's choice for the period, its reference value; bad measures refused") {
    const std::string cube = lesson("01-cube-pendulum");
    const Result r = run("info " + cube + " --json --accuracy 1e-4 --measure observable");
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    REQUIRE(j.contains("auto"));
    const auto& a = j["auto"];
    CHECK(a["measure"] == "observable");
    CHECK(a["cycles"] == 3);
    CHECK(a["met"] == true);
    CHECK(a["predicted_error"].get<double>() <= 1e-4);
    // the reference's period is the lesson's measured one (README: 2.555252 s, rigid theory 2.555220 s)
    CHECK(a["observables"]["period"]["reference"].get<double>() == doctest::Approx(2.555252).epsilon(2e-5));
    const double got = a["observables"]["period"]["predicted"].get<double>();
    const double ref = a["observables"]["period"]["reference"].get<double>();
    CHECK(std::fabs(got - ref) / ref == doctest::Approx(a["predicted_error"].get<double>()).epsilon(1e-9));
    const Result bad = run("info " + cube + " --accuracy 1e-4 --measure speed");
    CHECK(bad.code == 2);
    CHECK(bad.err.find("--measure: \"position\" (particle position error [m]) or \"observable\"") != std::string::npos);
    CHECK(run("info " + cube + " --measure observable").err.find("--measure: only with --accuracy") != std::string::npos);
    const Result both = run("run " + cube + " --accuracy 1e-4 --measure observable --horizon 1 --duration 0.01");
    CHECK(both.code == 2);
    CHECK(both.err.find("--horizon: not with --measure observable") != std::string::npos);
}

TEST_CASE("hooke run lesson 05 --integrator rattle --dt 1e-3: lands on the floor and rests; hooke info names the plane model") {
    // 3 s: the fall (0.5 s) and the impacts; then the body rests on a face, its kinetic energy
    // below the one step's gravity velocity, M (g h)^2 / 2 = 4.8e-5 J for M = 1 kg.
    const Result r = run("run " + lesson("05-irregular-object") + " --integrator rattle --dt 1e-3 --duration 3 --every 1");
    REQUIRE(r.code == 0);
    const std::string last = r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1);
    const double kinetic = std::stod(last.substr(last.find(',') + 1));
    CHECK(kinetic <= 0.5 * (9.81e-3) * (9.81e-3));
    const Result i = run("info " + lesson("05-irregular-object"));
    REQUIRE(i.code == 0);
    CHECK(i.out.find("planes         rattle, rattle4: inequality constraints") != std::string::npos);
    CHECK(i.out.find("its planes are inequality constraints") != std::string::npos);
    const Result j = run("info " + lesson("05-irregular-object") + " --json");
    REQUIRE(j.code == 0);
    CHECK(nlohmann::json::parse(j.out)["constraints"]["planes"] == "constraint");
}
