// Watched series ("watch", docs/protocol.md): particle coordinates and speeds, spring lengths and
// strains that the session adds to every frame, after the named diagnostics, for the plot builder.
#include <cmath>
#include <limits>
#include <set>
#include <string_view>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/diagnostics.hpp"
#include "protocol/fields.hpp"

namespace hooke {

using nlohmann::json;
using protocol::MessageError;

namespace {

/// Most series one session watches.
constexpr std::size_t max_watch = 32;

struct Quantity {
    const char* name;
    const char* unit;
    const char* label;
};
constexpr Quantity particle_quantities[] = {
    {"x", "m", "x"}, {"y", "m", "y"}, {"z", "m", "z"},
    {"vx", "m/s", "vx"}, {"vy", "m/s", "vy"}, {"vz", "m/s", "vz"}, {"speed", "m/s", "speed"}};
constexpr Quantity spring_quantities[] = {{"length", "m", "length"}, {"strain", "-", "strain"}};

template <std::size_t N>
const Quantity* find_quantity(const Quantity (&table)[N], const std::string& q) {
    for (const Quantity& k : table)
        if (q == k.name) return &k;
    return nullptr;
}

template <std::size_t N>
std::string quantity_list(const Quantity (&table)[N]) {
    std::string s;
    for (const Quantity& k : table) s += (s.empty() ? "" : ", ") + std::string(k.name);
    return s;
}

/// One entry of "series" (pointers in its errors are `ptr` + the field).
WatchSeries read_series(const json& s, const std::string& ptr, const SceneSpec& spec);

}  // namespace

Reply Controller::on_watch(const json& msg, Role) {
    need_scene();
    auto it = msg.find("series");
    if (it == msg.end()) throw MessageError("invalid", "/series", "required");
    if (!it->is_array()) throw MessageError("invalid", "/series", "must be an array, got " + protocol::short_dump(*it));
    if (it->size() > max_watch)
        throw MessageError("limit", "/series",
                           "at most " + std::to_string(max_watch) + " series, got " + std::to_string(it->size()));
    const SceneSpec& spec = sim_->spec();
    std::vector<WatchSeries> list;
    std::set<std::string> keys;
    for (std::size_t i = 0; i < it->size(); ++i) {
        const std::string ptr = "/series/" + std::to_string(i);
        const json& s = (*it)[i];
        if (!s.is_object()) throw MessageError("invalid", ptr, "must be an object {particle|spring, q}");
        for (auto f = s.begin(); f != s.end(); ++f)
            if (f.key() != "particle" && f.key() != "spring" && f.key() != "q")
                throw MessageError("invalid", ptr + "/" + protocol::pointer_key(f.key()), "unknown field");
        try {
            list.push_back(read_series(s, ptr, spec));
        } catch (const MessageError& e) {
            if (e.pointer.rfind(ptr, 0) == 0) throw;
            // a field helper's pointer is relative to the series: make it one into the message
            const std::string reason = std::string(e.what()).substr(e.pointer.size() + 2);
            throw MessageError(e.code, ptr + e.pointer, reason);
        }
        if (!keys.insert(list.back().key).second)
            throw MessageError("invalid", ptr, "\"" + list.back().key + "\" appears twice");
    }
    watch_ = std::move(list);
    watch_index_.clear();
    Reply out;
    out.broadcast.push_back(watching_event());
    out.frame = true;
    return out;
}

namespace {
WatchSeries read_series(const json& s, const std::string& ptr, const SceneSpec& spec) {
    const bool has_p = s.contains("particle"), has_s = s.contains("spring");
    if (has_p == has_s) throw MessageError("invalid", ptr, "give exactly one of \"particle\" or \"spring\"");
    WatchSeries w;
    w.spring = has_s;
    w.quantity = protocol::get_string(s, "q", 16);
    const Quantity* q = w.spring ? find_quantity(spring_quantities, w.quantity)
                                 : find_quantity(particle_quantities, w.quantity);
    if (!q)
        throw MessageError("invalid", ptr + "/q",
                           "unknown quantity \"" + w.quantity + "\" of a " + (w.spring ? "spring" : "particle") +
                               " (known: " + (w.spring ? quantity_list(spring_quantities) : quantity_list(particle_quantities)) + ")");
    if (w.spring) {
        const json& ref = s["spring"];
        if (ref.is_number_integer()) {
            const long long k = protocol::get_integer(s, "spring", 0, static_cast<long long>(spec.springs.size()) - 1);
            w.id = spec.springs[static_cast<std::size_t>(k)].id;
        } else {
            w.id = protocol::get_string(s, "spring", 128);
            if (!spec.find_spring(w.id))
                throw MessageError("invalid", ptr + "/spring", "no spring with id \"" + w.id + "\"");
        }
    } else {
        w.id = protocol::get_string(s, "particle", 128);
        if (!spec.find(w.id)) throw MessageError("invalid", ptr + "/particle", "no particle with id \"" + w.id + "\"");
    }
    w.key = w.quantity + ":" + w.id;
    w.unit = q->unit;
    return w;
}
}  // namespace

json Controller::watching_event() const {
    json series = json::array();
    for (const WatchSeries& w : watch_) {
        json s = {{"key", w.key}, {"q", w.quantity}, {"unit", w.unit},
                  {"label", w.quantity + " of " + (w.spring ? "spring " : "") + w.id}};
        s[w.spring ? "spring" : "particle"] = w.id;
        series.push_back(std::move(s));
    }
    return json{{"type", "watching"}, {"series", std::move(series)}};
}

void Controller::watch_values(std::vector<double>& out) const {
    out.assign(watch_.size(), std::numeric_limits<double>::quiet_NaN());
    if (!sim_) return;
    const Model& m = sim_->model();
    const State& st = sim_->state();
    // Find the targets once per model revision (one pass over the ids), not once per frame.
    if (watch_index_.size() != watch_.size() || watch_revision_ != sim_->revision()) {
        std::unordered_map<std::string_view, long> particles, springs;
        for (const WatchSeries& w : watch_) (w.spring ? springs : particles).emplace(w.id, -1);
        for (std::size_t j = 0; j < m.n; ++j)
            if (auto f = particles.find(m.ids[j]); f != particles.end() && f->second < 0) f->second = long(j);
        for (std::size_t j = 0; j < m.n_springs(); ++j)
            if (auto f = springs.find(m.spring_ids[j]); f != springs.end() && f->second < 0) f->second = long(j);
        watch_index_.clear();
        for (const WatchSeries& w : watch_) watch_index_.push_back((w.spring ? springs : particles)[w.id]);
        watch_revision_ = sim_->revision();
    }
    for (std::size_t i = 0; i < watch_.size(); ++i) {
        const WatchSeries& w = watch_[i];
        const long k = watch_index_[i];
        if (k < 0) continue;  // removed by an edit: a gap in the plot
        const std::size_t j = static_cast<std::size_t>(k);
        if (w.spring) {
            if (j >= m.n_springs() || m.spring_ids[j] != w.id) {
                watch_revision_ = ~std::uint64_t{0};  // another model at the same revision: find again
                continue;
            }
            if (w.quantity == "strain") {
                out[i] = spring_strain(m, st.x.data(), j);
            } else {
                const double* a = st.x.data() + 3 * m.spring_a[j];
                const double* b = st.x.data() + 3 * m.spring_b[j];
                out[i] = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                   (b[2] - a[2]) * (b[2] - a[2]));
            }
        } else {
            if (j >= m.n || m.ids[j] != w.id) {
                watch_revision_ = ~std::uint64_t{0};
                continue;
            }
            const double* x = st.x.data() + 3 * j;
            const double* v = st.v.data() + 3 * j;
            const std::string& q = w.quantity;
            if (q == "x") out[i] = x[0];
            else if (q == "y") out[i] = x[1];
            else if (q == "z") out[i] = x[2];
            else if (q == "vx") out[i] = v[0];
            else if (q == "vy") out[i] = v[1];
            else if (q == "vz") out[i] = v[2];
            else out[i] = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        }
    }
}

}  // namespace hooke
