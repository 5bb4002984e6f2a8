// Controller::saved / restore_saved: a session written to JSON and read back (the class server's
// resumable and persisted sessions). The document is data from disk or a client: every field is
// checked, the scene goes through the scene parser and its limits, and nothing changes on error.
#include <cmath>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "protocol/fields.hpp"

namespace hooke {

using nlohmann::json;
using protocol::MessageError;

namespace {

constexpr int saved_version = 1;

const char* status_text(SessionStatus s) {
    switch (s) {
        case SessionStatus::empty: return "empty";
        case SessionStatus::paused: return "paused";
        case SessionStatus::playing: return "playing";
        case SessionStatus::unstable: return "unstable";
    }
    return "paused";
}

double finite_number(const json& doc, const char* key) {
    auto it = doc.find(key);
    if (it == doc.end()) throw MessageError("invalid", std::string("/") + key, "required");
    if (!it->is_number() || !std::isfinite(it->get<double>()))
        throw MessageError("invalid", std::string("/") + key, "must be a finite number, got " + protocol::short_dump(*it));
    return it->get<double>();
}

std::vector<double> finite_vector(const json& state, const char* key, std::size_t size) {
    const std::string ptr = std::string("/state/") + key;
    auto it = state.find(key);
    if (it == state.end() || !it->is_array()) throw MessageError("invalid", ptr, "required, an array of numbers");
    if (it->size() != size)
        throw MessageError("invalid", ptr, "must have " + std::to_string(size) + " numbers (3 per particle), got " +
                                               std::to_string(it->size()));
    std::vector<double> out(size);
    for (std::size_t i = 0; i < size; ++i) {
        const json& x = (*it)[i];
        if (!x.is_number() || !std::isfinite(x.get<double>()))
            throw MessageError("invalid", ptr + "/" + std::to_string(i), "must be a finite number, got " + protocol::short_dump(x));
        out[i] = x.get<double>();
    }
    return out;
}

}  // namespace

json Controller::saved() const {
    if (!sim_) return nullptr;
    const State& st = sim_->state();
    json doc = {{"format", "hooke-session"},
                {"version", saved_version},
                {"status", status_text(status_)},
                {"rate", rate_},
                {"revision", sim_->revision()},
                {"energy_reference", sim_->energy_reference()},
                {"scene", scene_to_json(sim_->spec())},
                {"state", {{"t", st.t}, {"x", st.x}, {"v", st.v}, {"dissipated", st.dissipated}}}};
    if (!lesson_id_.empty()) doc["lesson"] = lesson_id_;
    if (!lesson_title_.empty()) doc["title"] = lesson_title_;
    return doc;
}

Reply Controller::restore_saved(const json& doc) {
    Reply out;
    try {
        if (!doc.is_object()) throw MessageError("invalid", "", "a saved session must be a JSON object");
        if (doc.value("format", std::string()) != "hooke-session")
            throw MessageError("invalid", "/format", "must be \"hooke-session\"");
        if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"].get<int>() != saved_version)
            throw MessageError("invalid", "/version", "must be " + std::to_string(saved_version));
        const std::string lesson = protocol::get_string(doc, "lesson", 128, std::string());
        const std::string title = protocol::get_string(doc, "title", 512, std::string());
        const double rate = protocol::get_number(doc, "rate", limits_.min_rate, limits_.max_rate, 1.0);
        const double energy_reference = finite_number(doc, "energy_reference");
        auto scene = doc.find("scene");
        if (scene == doc.end() || !scene->is_object()) throw MessageError("invalid", "/scene", "required, a scene object");
        auto count = [&](const char* key, std::size_t max) {
            auto it = scene->find(key);
            if (it != scene->end() && it->is_array() && it->size() > max)
                throw MessageError("limit", std::string("/scene/") + key,
                                   "at most " + std::to_string(max) + " " + key + " per scene, got " + std::to_string(it->size()));
        };
        count("particles", limits_.scene.max_particles);
        count("springs", limits_.scene.max_springs);
        count("planes", limits_.scene.max_planes);
        std::unique_ptr<Simulation> sim;
        try {
            sim = std::make_unique<Simulation>(parse_scene_json(*scene, limits_.scene), limits_.scene);
        } catch (const SceneError& e) {
            const std::string ptr = e.issues().empty() ? "/scene" : "/scene" + e.issues().front().pointer;
            throw MessageError("invalid", ptr, e.issues().empty() ? std::string(e.what()) : e.issues().front().message);
        }
        auto state = doc.find("state");
        if (state == doc.end() || !state->is_object()) throw MessageError("invalid", "/state", "required, an object");
        Snapshot snap = sim->snapshot();
        const std::size_t dof = snap.state.x.size();
        State st;
        st.t = finite_number(*state, "t");
        st.dissipated = finite_number(*state, "dissipated");
        st.x = finite_vector(*state, "x", dof);
        st.v = finite_vector(*state, "v", dof);
        snap.state = std::move(st);
        snap.energy_reference = energy_reference;
        try {
            sim->restore(snap);
        } catch (const SceneError& e) {
            throw MessageError("invalid", "/state", e.what());
        }
        sim_ = std::move(sim);
        lesson_id_ = lesson;
        lesson_title_ = title;
        snapshots_.clear();
        snapshot_order_.clear();
        rate_ = rate;
        behind_ = false;
        out = restarted("restore", SessionStatus::paused, true);
    } catch (const MessageError& e) {
        out.reply.push_back(error_event(e.code, e.pointer, e.what()));
    } catch (const std::exception& e) {
        out.reply.push_back(error_event("invalid", "", std::string("saved session rejected: ") + e.what()));
    }
    return out;
}

}  // namespace hooke
