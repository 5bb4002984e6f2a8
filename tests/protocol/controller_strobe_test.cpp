// The stroboscope ("strobe", docs/protocol.md): frames show the body at flash instants one spin
// period apart (the top's spin diagnostic) or 1/hz apart. The flash instants keep their ideal
// schedule to half a step, the positions shown are the run's state at that instant bit for bit,
// and the run itself is the run without the stroboscope (same state hash).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/lesson.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {
std::optional<LessonFiles> lesson_files(const std::string& id) {
    const std::string dir = test::source_dir() + "/lessons/" + id;
    if (!valid_lesson_id(id) || !std::filesystem::is_directory(dir)) return std::nullopt;
    return LessonFiles{id, test::read_text(dir + "/scene.json"), test::read_text(dir + "/lesson.md"),
                       test::read_text(dir + "/expected.json"), test::read_text(dir + "/lesson.json")};
}
Controller lesson_controller() { return Controller(ControllerLimits{}, lesson_files, "worker"); }
Reply send(Controller& c, const json& msg) { return c.handle(msg.dump(), Role::solo); }
json find_event(const Reply& r, const std::string& type) {
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const auto& e : *list)
            if (e["type"] == type) return e;
    return nullptr;
}
FrameView frame_of(Controller& c) {
    auto bytes = c.frame(0.0, true);
    auto f = decode_frame(bytes.data(), bytes.size());
    REQUIRE(f.has_value());
    return *f;
}
double diag(const FrameView& f, const char* name) { return f.diagnostics[frame_format::diagnostic_index(name)]; }
/// Positions (float32, as a frame carries them) of a controller's current state, read from a
/// frame of a second controller without the stroboscope stepped to the same step count.
std::vector<float> positions_after(const json& load, std::size_t steps) {
    Controller ref = lesson_controller();
    send(ref, load);
    send(ref, {{"type", "step"}, {"n", steps}});
    return frame_of(ref).positions;
}
}  // namespace

TEST_CASE("strobe at the spin: flashes one spin period apart, the body as it was at each flash, the run unchanged") {
    const json load = {{"type", "load"}, {"lesson", "02-top"}};
    Controller c = lesson_controller();
    send(c, load);
    const double dt = c.simulation()->dt();
    const double spin0 = diag(frame_of(c), "spin");
    REQUIRE(spin0 == doctest::Approx(100).epsilon(1e-3));  // lesson.json: omega = 100 rad/s
    Reply r = send(c, {{"type", "strobe"}, {"on", true}});
    const json e = find_event(r, "strobe");
    REQUIRE(e.is_object());
    CHECK(e["on"] == true);
    CHECK(e["hz"].is_null());
    CHECK(e["period"].get<double>() == doctest::Approx(2 * std::numbers::pi / spin0).epsilon(1e-12));
    CHECK(r.frame);
    FrameView f = frame_of(c);
    CHECK(diag(f, "strobe_t") == 0);  // the state it was switched on at is the first flash
    CHECK(diag(f, "strobe_period") == doctest::Approx(2 * std::numbers::pi / spin0).epsilon(1e-12));

    // play 0.6 s of simulated time in wall-clock ticks of 1/60 s: ~9 spin turns
    send(c, {{"type", "play"}});
    std::vector<double> flashes{0}, periods{diag(f, "strobe_period")};
    std::size_t frames = 0;
    while (c.simulation()->state().t < 0.6) {
        c.advance(1.0 / 60);
        f = frame_of(c);
        ++frames;
        const double ts = diag(f, "strobe_t");
        REQUIRE(std::isfinite(ts));
        CHECK(ts <= f.t);
        CHECK(f.t - ts < diag(f, "strobe_period") + dt);  // never more than one interval behind
        if (ts != flashes.back()) {
            flashes.push_back(ts);
            periods.push_back(diag(f, "strobe_period"));
            // the frame's positions are the run's state at that flash, bit for bit
            const auto steps = static_cast<std::size_t>(std::llround(ts / dt));
            CHECK(f.positions == positions_after(load, steps));
        }
    }
    CHECK(frames >= 36);
    REQUIRE(flashes.size() >= 8);
    // the ideal schedule: flash k at t_(k-1, ideal) + the spin period measured at flash k-1, each
    // taken at the step nearest to it (half a step); the error does not accumulate
    double ideal = 0;
    for (std::size_t k = 1; k < flashes.size(); ++k) {
        ideal += periods[k - 1];
        CHECK(std::abs(flashes[k] - ideal) <= 0.5 * dt + 1e-12);
        CHECK(periods[k] == doctest::Approx(2 * std::numbers::pi / 100).epsilon(2e-3));  // L . e3 / I3 is conserved
    }
    // the run is the run without the stroboscope: same state hash after the same steps
    send(c, {{"type", "pause"}});
    const auto steps = static_cast<std::size_t>(std::llround(c.simulation()->state().t / dt));
    Controller ref = lesson_controller();
    send(ref, load);
    send(ref, {{"type", "step"}, {"n", steps}});
    CHECK(frame_of(ref).hash == frame_of(c).hash);

    // off again: the frame shows the current state
    r = send(c, {{"type", "strobe"}, {"on", false}});
    CHECK(find_event(r, "strobe")["on"] == false);
    f = frame_of(c);
    CHECK(std::isnan(diag(f, "strobe_t")));
    CHECK(std::isnan(diag(f, "strobe_period")));
    CHECK(f.positions == frame_of(ref).positions);
}

TEST_CASE("strobe at a chosen frequency, on any scene; a step message and a reset restart the schedule") {
    Controller c = lesson_controller();
    send(c, {{"type", "load"}, {"lesson", "01-cube-pendulum"}});
    const double dt = c.simulation()->dt();
    // the cube is not a top: following its spin is refused, naming the field to give
    json err = send(c, {{"type", "strobe"}, {"on", true}}).reply.at(0);
    CHECK(err["type"] == "error");
    CHECK(err["pointer"] == "/hz");
    CHECK(err["message"].get<std::string>().find("not a top") != std::string::npos);
    CHECK(send(c, {{"type", "strobe"}, {"on", true}, {"hz", -2}}).reply.at(0)["pointer"] == "/hz");
    CHECK(send(c, {{"type", "strobe"}, {"on", true}, {"hz", 0}}).reply.at(0)["pointer"] == "/hz");
    CHECK(send(c, {{"type", "strobe"}, {"on", true}, {"hz", 1e6}}).reply.at(0)["pointer"] == "/hz");
    CHECK(send(c, {{"type", "strobe"}, {"on", "yes"}}).reply.at(0)["pointer"] == "/on");
    CHECK(std::isnan(diag(frame_of(c), "strobe_t")));  // refused: still off

    const double hz = 7.0;  // 1/7 s is no whole number of steps: each flash is the nearest step
    Reply r = send(c, {{"type", "strobe"}, {"on", true}, {"hz", hz}});
    CHECK(find_event(r, "strobe")["hz"] == hz);
    CHECK(find_event(r, "strobe")["period"].get<double>() == doctest::Approx(1 / hz).epsilon(1e-12));
    for (int k = 1; k <= 5; ++k) {
        send(c, {{"type", "step"}, {"n", static_cast<long long>(std::ceil(1 / (hz * dt))) + 3}});
        const FrameView f = frame_of(c);
        const double ts = diag(f, "strobe_t");
        CHECK(std::abs(ts - k / hz) <= 0.5 * dt + 1e-12);
        CHECK(f.t > ts);
    }
    send(c, {{"type", "reset"}});
    CHECK(diag(frame_of(c), "strobe_t") == 0);  // t went back: the state shown is the new state
    send(c, {{"type", "step"}, {"n", 10}});
    CHECK(diag(frame_of(c), "strobe_t") == 0);  // 10 steps are less than 1/7 s
}
