// The loaded lesson's parameters ("set_param", docs/protocol.md): live ones (k, c, m, g, dt) are
// edits of the running scene; the others are arguments of the lesson's generator, which builds the
// scene again and restarts it. Also the lesson's theory values for the current scene.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/generators.hpp"
#include "hooke/lesson.hpp"
#include "hooke/observables.hpp"
#include "protocol/fields.hpp"

namespace hooke {

using nlohmann::json;
using protocol::MessageError;

namespace {

/// Parameters applied as edits of the running scene (no regeneration).
bool live_name(const std::string& name) {
    return name == "k" || name == "c" || name == "m" || name == "g" || name == "dt";
}

bool is_generator_arg(const LessonMeta& meta, const std::string& name) {
    const std::vector<std::string> names = generate_parameters(meta.preset);
    return std::find(names.begin(), names.end(), name) != names.end();
}

std::string number_text(double x) { return json(x).dump(); }

std::string parameter_list(const LessonMeta& meta) {
    std::string s;
    for (const LessonParameter& p : meta.parameters) s += (s.empty() ? "" : ", ") + p.name;
    return s.empty() ? "none" : s;
}

}  // namespace

void Controller::adopt_lesson(const std::string& lesson_json) {
    lesson_meta_.reset();
    lesson_readouts_ = false;
    param_values_.clear();
    param_targets_.clear();
    theory_ = json::object();
    if (lesson_json.empty() || !sim_) return;
    try {
        lesson_meta_ = std::make_shared<const LessonMeta>(parse_lesson(lesson_json, lesson_id_));
    } catch (const LessonError&) {
        return;  // the scene still runs; a lesson.json that does not parse offers no parameters
    }
    for (const LessonParameter& p : lesson_meta_->parameters) param_values_[p.name] = p.def;
    // the live readouts measure periods, a top's nutation and its precession
    for (const LessonObservable& o : lesson_meta_->observables)
        for (const char* word : {"period", "nutation", "precession"})
            if (o.name.find(word) != std::string::npos) lesson_readouts_ = true;
    find_param_targets();
    refresh_theory();
}

void Controller::find_param_targets() {
    // A live m, k or c edits the particles (springs) whose value in the freshly built scene is the
    // one the scene was made with: the parameter's value when the generator takes it, else its
    // default (the top's ring masses, the unbalanced top's r0, the rope's end mass).
    param_targets_.clear();
    if (!lesson_meta_ || !sim_) return;
    const SceneSpec& spec = sim_->spec();
    for (const LessonParameter& p : lesson_meta_->parameters) {
        if (!p.live || (p.name != "m" && p.name != "k" && p.name != "c")) continue;
        const double made_with = is_generator_arg(*lesson_meta_, p.name) ? param_values_[p.name] : p.def;
        std::vector<std::string>& ids = param_targets_[p.name];
        if (p.name == "m") {
            for (const ParticleSpec& q : spec.particles)
                if (q.m == made_with) ids.push_back(q.id);
        } else {
            for (const SpringSpec& s : spec.springs)
                if ((p.name == "k" ? s.k : s.c) == made_with) ids.push_back(s.id);
        }
    }
}

void Controller::refresh_theory() {
    theory_ = json::object();
    if (!lesson_meta_ || !sim_) return;
    LessonReport report;
    try {
        report = analyze_lesson(sim_->spec(), lesson_meta_->analysis_kind, 0.0);  // theory only: no steps
    } catch (const std::exception&) {
        return;
    }
    for (const LessonObservable& o : lesson_meta_->observables) {
        if (o.tolerance < 0 && o.tolerance_abs < 0) continue;
        if (!o.compare.empty()) continue;  // a limit, not a value to draw
        const Observable* r = report.find(o.name);
        if (!r || !std::isfinite(r->theory) || r->theory == 0) continue;  // conservation laws: 0
        theory_[o.name] = {{"label", o.label}, {"unit", o.unit}, {"value", r->theory},
                           {"tolerance", o.tolerance >= 0 ? json(o.tolerance) : json(nullptr)},
                           {"tolerance_abs", o.tolerance_abs >= 0 ? json(o.tolerance_abs) : json(nullptr)}};
    }
}

void Controller::add_lesson_fields(json& loaded) const {
    if (!lesson_meta_) return;
    json pars = json::array();
    for (const LessonParameter& p : lesson_meta_->parameters) {
        auto it = param_values_.find(p.name);
        pars.push_back({{"name", p.name}, {"label", p.label}, {"unit", p.unit}, {"min", p.min}, {"max", p.max},
                        {"default", p.def}, {"scale", p.scale}, {"live", p.live && live_name(p.name)},
                        {"value", it == param_values_.end() ? p.def : it->second}});
    }
    loaded["parameters"] = std::move(pars);
    loaded["theory"] = theory_;
}

Reply Controller::on_set_param(const json& msg, Role) {
    need_scene();
    if (!lesson_meta_)
        throw MessageError("invalid", "/name",
                           "the scene was not loaded from a lesson: it has no parameters (load a lesson, or edit the scene)");
    const LessonMeta& meta = *lesson_meta_;
    const std::string name = protocol::get_string(msg, "name", 64);
    auto p = std::find_if(meta.parameters.begin(), meta.parameters.end(),
                          [&](const LessonParameter& q) { return q.name == name; });
    if (p == meta.parameters.end())
        throw MessageError("invalid", "/name",
                           "lesson \"" + lesson_id_ + "\" has no parameter \"" + name + "\" (it has: " +
                               parameter_list(meta) + ")");
    const double value = protocol::get_number(msg, "value", p->min, p->max);

    Reply out;
    const bool live = p->live && live_name(name);
    if (live) {
        json edits = json::array();
        if (name == "dt") {
            edits.push_back({{"op", "set_dt"}, {"dt", value}});
        } else if (name == "g") {
            edits.push_back({{"op", "set_gravity"}, {"g", json::array({0.0, 0.0, -value})}});
        } else {
            const auto& ids = param_targets_[name];
            if (ids.empty())
                throw MessageError("invalid", "/name",
                                   "parameter \"" + name + "\" matches no " + (name == "m" ? "particle" : "spring") +
                                       " of the current scene (it was built again with other values, or edited)");
            for (const std::string& id : ids) {
                if (name == "m") edits.push_back({{"op", "set_particle"}, {"id", id}, {"m", value}});
                else edits.push_back({{"op", "set_spring"}, {"id", id}, {name, value}});
            }
        }
        try {
            out = do_edit(edits, "", true);
        } catch (const MessageError& e) {
            throw MessageError(e.code, "/value", std::string(e.what()));
        }
        param_values_[name] = value;
    } else {
        if (!is_generator_arg(meta, name))
            throw MessageError("invalid", "/name",
                               "parameter \"" + name + "\" is neither live (k, c, m, g, dt) nor an argument of the \"" +
                                   meta.preset + "\" generator");
        std::map<std::string, double> values = param_values_;
        values[name] = value;
        json args = meta.generator_args;
        for (const LessonParameter& q : meta.parameters)
            if (is_generator_arg(meta, q.name)) args[q.name] = values[q.name];
        std::vector<std::pair<std::string, std::string>> params;
        for (auto it = args.begin(); it != args.end(); ++it)
            params.emplace_back(it.key(), it->is_string() ? it->get<std::string>() : it->dump());
        std::unique_ptr<Simulation> sim;
        try {
            SceneSpec spec = generate(meta.preset, params);
            spec.name = meta.title;
            sim = std::make_unique<Simulation>(std::move(spec), limits_.scene);
        } catch (const std::exception& e) {
            throw MessageError("invalid", "/value",
                               "no scene for " + name + " = " + number_text(value) + ": " + e.what());
        }
        // Live parameters the generator does not take (a mass) keep their values in the new scene.
        std::swap(sim_, sim);
        const std::map<std::string, double> before = param_values_;
        param_values_ = values;
        find_param_targets();
        try {
            for (const LessonParameter& q : meta.parameters) {
                if (!q.live || !live_name(q.name) || is_generator_arg(meta, q.name) || values[q.name] == q.def) continue;
                const double v = values[q.name];
                if (q.name == "g") {
                    sim_->apply_edit({{"op", "set_gravity"}, {"g", json::array({0.0, 0.0, -v})}});
                } else if (q.name == "dt") {
                    sim_->apply_edit({{"op", "set_dt"}, {"dt", v}});
                } else {
                    for (const std::string& id : param_targets_[q.name]) {
                        if (q.name == "m") sim_->apply_edit({{"op", "set_particle"}, {"id", id}, {"m", v}});
                        else sim_->apply_edit({{"op", "set_spring"}, {"id", id}, {q.name, v}});
                    }
                }
            }
        } catch (const std::exception& e) {
            std::swap(sim_, sim);
            param_values_ = before;
            find_param_targets();
            throw MessageError("invalid", "/value", std::string("the new scene rejected a live parameter: ") + e.what());
        }
        snapshots_.clear();
        snapshot_order_.clear();
        behind_ = false;
        top_trace_ = TopTrace{};
        watch_index_.clear();
        refresh_theory();
        out = restarted("param", SessionStatus::paused, true);
    }
    if (live) refresh_theory();
    json pars = json::object();
    for (const auto& [k, v] : param_values_) pars[k] = v;
    out.broadcast.push_back(json{{"type", "param"}, {"name", name}, {"value", value}, {"regenerated", !live},
                                 {"values", pars}, {"theory", theory_}});
    return out;
}

}  // namespace hooke
