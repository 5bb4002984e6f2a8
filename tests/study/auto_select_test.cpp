// The accuracy dial (hooke/auto_select.hpp): on every lesson the chosen run meets its target when
// checked against the study's own DOP853 reference, and costs at most twice the cheapest point of
// the study's default grid that meets the same target.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "hooke/auto_select.hpp"
#include "hooke/integrator.hpp"
#include "hooke/simulation.hpp"
#include "hooke/study.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {
const char* const kLessons[] = {"01-cube-pendulum", "02-top",        "03-elongated-top", "04-unbalanced-top",
                                "05-irregular-object", "06-free-top", "07-rope",          "08-stability"};
}

TEST_CASE("auto meets its target on every lesson and costs at most 2x the best of the study's grid") {
    AutoOptions opt;
    opt.target = 1e-5;  // [m] over the horizon
    opt.horizon = 0.1;
    opt.samples = 5;
    for (const char* id : kLessons) {
        CAPTURE(id);
        const SceneSpec spec = test::lesson_scene(id);
        const AutoChoice c = choose_integrator(spec, opt);
        MESSAGE(c.summary());
        REQUIRE(c.met);
        CHECK(c.predicted_error <= opt.target);

        // Independent check: the study (its own reference run and error code) at the chosen point.
        StudyOptions so;
        so.integrators = {c.spec.name};
        so.duration = opt.horizon;
        so.samples = opt.samples;
        so.repeats = 1;
        const bool adaptive = c.spec.options.count("rtol") != 0;
        if (adaptive) so.tols = {c.spec.options.at("rtol")};
        else so.dts = {c.spec.dt};
        const StudyResult sr = run_study(spec, so);
        REQUIRE(sr.rows.size() == 1);
        CHECK(sr.rows[0].stable);
        CHECK(sr.rows[0].max_error <= opt.target);

        // The study's default grid: every integrator at dt x {4, 2, 1, 1/2, 1/4}, the adaptive ones
        // at tol 1e-4 .. 1e-10; its cheapest point that meets the target.
        AutoReference ref(spec, opt);
        double best = INFINITY;
        std::string best_label;
        for (const auto& name : integrator_names()) {
            IntegratorSpec is;
            is.name = name;
            if (make_integrator(name)->adaptive()) {
                for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
                    is.dt = spec.integrator.dt;
                    is.options = {{"rtol", tol}, {"atol", tol}};
                    const AutoPilot p = ref.measure(is);
                    if (p.meets && double(p.work) < best) best = double(p.work), best_label = name + " tol " + std::to_string(tol);
                }
            } else {
                for (double f : {4.0, 2.0, 1.0, 0.5, 0.25}) {
                    is.dt = spec.integrator.dt * f;
                    const AutoPilot p = ref.measure(is);
                    if (p.meets && double(p.work) < best) best = double(p.work), best_label = name + " dt " + std::to_string(is.dt);
                }
            }
        }
        CAPTURE(best_label);
        if (std::isfinite(best)) CHECK(c.work_per_second * opt.horizon <= 2 * best);
        else MESSAGE("no point of the study's grid meets the target; auto found one beyond it");
    }
}

TEST_CASE("auto in a scene and its bad options") {
    SceneSpec spec = test::lesson_scene("01-cube-pendulum");
    spec.integrator.name = "auto";
    spec.integrator.options = {{"target", 1e-4}, {"horizon", 0.05}};
    Simulation sim(spec);
    REQUIRE(sim.auto_choice().has_value());
    CHECK(sim.spec().integrator.name == sim.auto_choice()->spec.name);
    CHECK(sim.spec().integrator.name != "auto");
    CHECK(sim.auto_choice()->summary().find("predicted error") != std::string::npos);
    auto rejected = [&](std::map<std::string, double> options, const std::string& words) {
        SceneSpec s = spec;
        s.integrator.options = std::move(options);
        try {
            Simulation bad(s);
            FAIL("accepted");
        } catch (const SceneError& e) {
            CHECK(e.issues()[0].pointer == "/integrator/options");
            CHECK(e.issues()[0].message.find(words) != std::string::npos);
        }
    };
    rejected({}, "option 'target' (the position error accepted [m]) is required");
    rejected({{"target", -1}}, "'target' must be a position error > 0");
    rejected({{"target", 1e-3}, {"horizon", 0}}, "'horizon' must be in (0, 10]");
    rejected({{"target", 1e-3}, {"substeps", 4}}, "unknown option 'substeps'");
}
