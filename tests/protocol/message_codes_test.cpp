// Every message the core writes for a person (advisor warnings, blow-ups, the accuracy dial's
// choice, errors) also goes out as a code with its parameters (docs/protocol.md, "Message codes"),
// so a page can say it in its own language: each path has its code, and the parameters are the
// numbers the English message states.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

const MessageParam* param(const MessageParams& ps, const std::string& name) {
    for (const auto& p : ps)
        if (p.name == name) return &p;
    return nullptr;
}

double num(const MessageParams& ps, const std::string& name) {
    const MessageParam* p = param(ps, name);
    REQUIRE_MESSAGE(p != nullptr, "no parameter " << name);
    CHECK_FALSE(p->is_text);
    return p->number;
}

std::string fmt(const char* f, double x) {
    char b[64];
    std::snprintf(b, sizeof b, f, x);
    return b;
}

/// A warning's strain as its message writes it ("%.3g %%" of 100 x).
std::string pct(double x) { return fmt("%.3g %%", 100 * x); }

json send(Controller& c, const json& msg) {
    Reply r = c.handle(msg.dump(), Role::solo);
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const auto& e : *list)
            if (e["type"] == "error" || e["type"] == "blowup") return e;
    return nullptr;
}

json find(const Reply& r, const std::string& type) {
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const auto& e : *list)
            if (e["type"] == type) return e;
    return nullptr;
}

}  // namespace

TEST_CASE("advisor warnings: each code carries the numbers of its message") {
    SUBCASE("strain_at_rest: springs 10 % longer than their rest length") {
        SceneSpec s = make_cube(CubeParams{});
        for (auto& sp : s.springs) {
            const auto& a = s.particles[sp.a].x;
            const auto& b = s.particles[sp.b].x;
            sp.rest = std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) / 1.1;
        }
        const StabilityReport r = Simulation(s).advisor();
        const AdvisorWarning* w = nullptr;
        for (const auto& x : r.warnings)
            if (x.code == "strain_at_rest") w = &x;
        REQUIRE(w != nullptr);
        CHECK(num(w->params, "strain") == w->value);
        CHECK(num(w->params, "strain") == doctest::Approx(0.1).epsilon(1e-9));
        CHECK(num(w->params, "limit") == w->limit);
        CHECK(w->message.find("strained by " + pct(w->value) + " in the initial state (above " + pct(w->limit) + ")") !=
              std::string::npos);
    }
    SUBCASE("collapse_under_gravity: a 1000 kg cube on 1e3 N/m springs") {
        CubeParams p;
        p.k = 1e3;
        p.mass = 1e3;
        const StabilityReport r = Simulation(make_cube(p)).advisor();
        REQUIRE(!r.warnings.empty());
        const AdvisorWarning& w = r.warnings[0];
        CHECK(w.code == "collapse_under_gravity");
        CHECK(num(w.params, "limit") == w.limit);
        const double strain = num(w.params, "strain");
        CHECK(strain == w.value);
        const std::string stated = std::isfinite(strain) ? pct(strain) : std::string("without bound");
        CHECK(w.message.find("springs stretch by " + stated + " (above " + pct(w.limit) + ")") != std::string::npos);
    }
    SUBCASE("spin_near_omega_max / strain_under_spin: a soft top spun at 1000 rad/s") {
        TopParams p;
        p.k = 1e3;
        p.omega = 1000;
        const StabilityReport r = Simulation(make_top(p)).advisor();
        std::size_t seen = 0;
        for (const auto& w : r.warnings) {
            CAPTURE(w.code);
            CHECK(!w.params.empty());
            if (w.code == "spin_near_omega_max") {
                ++seen;
                CHECK(num(w.params, "omega_max") == r.omega_max);
                CHECK(num(w.params, "omega_body") == r.omega_body);
                CHECK(num(w.params, "ratio") == w.value);
                CHECK(num(w.params, "limit") == w.limit);
                CHECK(w.message.find(fmt("omega_max = %.3g rad/s", r.omega_max)) == 0);
                CHECK(w.message.find(fmt("the rotation rate %.3g rad/s", r.omega_body)) != std::string::npos);
            } else if (w.code == "strain_under_spin" || w.code == "collapse_under_gravity") {
                ++seen;
                CHECK(num(w.params, "strain") == w.value);
            }
        }
        CHECK(seen >= 1);
    }
}

TEST_CASE("blow-ups: the instability's code and the reason's, with the numbers of the message") {
    SUBCASE("unstable_above_limit: the top at the paper's dt = 5e-4 with RK4") {
        TopParams p;
        p.dt = 5e-4;
        Simulation sim(make_top(p));
        CHECK(sim.step(2000) == RunStatus::unstable);
        REQUIRE(sim.blowup());
        const BlowUp& b = *sim.blowup();
        CHECK(b.code == "unstable_above_limit");
        CHECK((b.reason_code == "non_finite" || b.reason_code == "energy_grew"));
        CHECK(num(b.params, "t") == b.t_detected);
        CHECK(num(b.params, "dt") == b.h);
        CHECK(num(b.params, "stable_dt") == b.stable_dt);
        REQUIRE(param(b.params, "integrator") != nullptr);
        CHECK(param(b.params, "integrator")->is_text);
        CHECK(param(b.params, "integrator")->text == "RK4");
        const double ho = num(b.params, "h_omega"), limit = num(b.params, "limit");
        CHECK(ho > limit);
        CHECK(b.message.rfind(fmt("unstable at t = %.6g: ", b.t_detected) + fmt("h*omega_step = %.3g", ho) +
                                  " exceeds RK4's limit " + fmt("%.3g", limit) + "; stable for dt <= " + fmt("%.2e", b.stable_dt),
                              0) == 0);
        if (b.reason_code == "energy_grew") {
            CHECK(b.message.find(fmt("energy E + W grew by %.3g J", num(b.params, "excess"))) != std::string::npos);
            CHECK(b.message.find(fmt("(limit %.3g J)", num(b.params, "excess_limit"))) != std::string::npos);
        } else {
            CHECK(b.message.find("(non-finite state)") != std::string::npos);
        }
    }
    SUBCASE("unstable_every_dt: explicit Euler on undamped springs") {
        CubeParams p;
        p.c = 0;
        SceneSpec s = make_cube(p);
        s.integrator.name = "explicit_euler";
        Simulation sim(s);
        CHECK(sim.step(200000) == RunStatus::unstable);
        REQUIRE(sim.blowup());
        CHECK(sim.blowup()->code == "unstable_every_dt");
        CHECK(sim.blowup()->message.find("is unstable at every dt on undamped springs") != std::string::npos);
        CHECK(num(sim.blowup()->params, "h_omega") > 0);
    }
    SUBCASE("step_failed: an integrator that cannot take the step") {
        CubeParams p;
        p.k = 1e9;
        SceneSpec spec = make_cube(p);
        spec.integrator = {"rk45", 1e-3, {{"rtol", 1e-10}, {"atol", 1e-12}, {"min_step", 1e-4}}, {}};
        Simulation sim(spec);
        CHECK(sim.step(10) == RunStatus::unstable);
        REQUIRE(sim.blowup());
        const BlowUp& b = *sim.blowup();
        CHECK(b.code == "step_failed");
        CHECK(b.reason_code == "step_failed");
        CHECK(num(b.params, "t") == 0);
        REQUIRE(param(b.params, "why") != nullptr);
        CHECK(b.message == "step failed at t = 0: " + param(b.params, "why")->text);
    }
    SUBCASE("unstable_constraint and unstable_within_limit: the report for a constraint method, and below the limit") {
        Simulation sim(make_top(TopParams{}));
        const StabilityReport& r = sim.advisor();
        const CodedMessage c = instability_report(0.5, 1e-3, r, "rattle");
        CHECK(c.code == "unstable_constraint");
        for (const char* n : {"t", "dt", "h_omega", "stable_dt", "constraints", "omega_soft", "omega_body", "omega_step", "dt_turn"}) {
            CAPTURE(n);
            CHECK(param(c.params, n) != nullptr);
        }
        CHECK(c.message == instability_message(0.5, 1e-3, r, "rattle"));
        const auto* rk4 = r.find("rk4");
        REQUIRE(rk4 != nullptr);
        const CodedMessage below = instability_report(0.5, 0.5 * rk4->stable_dt, r, "rk4");
        CHECK(below.code == "unstable_within_limit");
        CHECK(num(below.params, "try_dt") == 0.25 * rk4->stable_dt);
        const CodedMessage unknown = instability_report(0.5, 1e-3, r, "no_such_method");
        CHECK(unknown.code == "unstable_unknown_integrator");
    }
}

TEST_CASE("protocol events carry code and params beside the English message") {
    Controller c;
    SUBCASE("advisor warnings and the blow-up event") {
        CubeParams p;
        p.k = 1e3;
        p.mass = 1e3;
        Reply r = c.handle(json{{"type", "load"}, {"scene", json::parse(scene_to_json_text(make_cube(p)))}}.dump(), Role::solo);
        const json a = find(r, "advisor");
        REQUIRE(a.is_object());
        REQUIRE(!a["warnings"].empty());
        for (const auto& w : a["warnings"]) {
            CHECK(w["code"].is_string());
            CHECK(w["message"].is_string());
            REQUIRE(w["params"].is_object());
            CHECK(w["params"]["limit"] == w["limit"]);
        }
        TopParams tp;
        tp.dt = 5e-4;
        c.handle(json{{"type", "load"}, {"scene", json::parse(scene_to_json_text(make_top(tp)))}}.dump(), Role::solo);
        const json b = send(c, {{"type", "step"}, {"n", 2000}});
        REQUIRE(b["type"] == "blowup");
        CHECK(b["code"] == "unstable_above_limit");
        CHECK(b["reason_code"].is_string());
        REQUIRE(b["params"].is_object());
        CHECK(b["params"]["t"] == b["t_detected"]);
        CHECK(b["params"]["dt"] == b["h"]);
        CHECK(b["params"]["integrator"] == "RK4");
        CHECK(b["message"].get<std::string>().rfind("unstable at t = ", 0) == 0);
    }
    SUBCASE("the accuracy dial's choice") {
        json scene = json::parse(scene_to_json_text(make_cube(CubeParams{})));
        scene["integrator"] = {{"name", "auto"}, {"dt", 5e-4}, {"options", {{"target", 1e-2}}}};
        const json a = find(c.handle(json{{"type", "load"}, {"scene", scene}}.dump(), Role::solo), "advisor");
        REQUIRE(a.contains("auto"));
        const json& au = a["auto"];
        CHECK((au["code"] == "auto_met" || au["code"] == "auto_not_met"));
        CHECK((au["code"] == "auto_met") == au["met"].get<bool>());
        CHECK(au["params"]["target"] == au["target"]);
        CHECK(au["params"]["predicted_error"] == au["predicted_error"]);
        CHECK(au["params"]["integrator"] == a["integrator"]);
        CHECK((au["params"].contains("dt") != au["params"].contains("tol")));
        CHECK(au["summary"].get<std::string>().find("auto: " + a["integrator"].get<std::string>()) == 0);
    }
    SUBCASE("every error has a code of the documented set and a JSON pointer") {
        const std::set<std::string> codes = {"bad_json", "invalid", "too_large", "unknown_type", "read_only",
                                             "not_loaded", "not_found", "unsupported", "limit"};
        const std::vector<std::string> bad = {
            "{not json", "[1, 2]", R"({"type": 3})", R"({"type": "fly"})", R"({"type": "play"})",
            R"({"type": "load"})", R"({"type": "load", "lesson": "no-such-lesson"})",
            R"({"type": "load", "scene": {"particles": "x"}})", R"({"type": "restore", "name": "none"})",
            R"({"type": "host", "class": "ABC", "token": "x"})", R"({"type": "pause", "colour": 1})",
            std::string(2'000'000, ' '),
        };
        for (const auto& text : bad) {
            CAPTURE(text.substr(0, 60));
            Reply r = c.handle(text, Role::solo);
            const json e = find(r, "error");
            REQUIRE(e.is_object());
            CHECK(codes.count(e["code"].get<std::string>()) == 1);
            CHECK(e["pointer"].is_string());
            CHECK(!e["message"].get<std::string>().empty());
        }
        const json ro = find(c.handle(R"({"type": "play"})", Role::viewer), "error");
        REQUIRE(ro.is_object());
        CHECK(ro["code"] == "read_only");
    }
}
