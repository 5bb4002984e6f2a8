// SceneSpec -> scene JSON: explicit coordinates, spring ends by id, a defaults block when every
// spring shares k and c (keeps lesson files short and easy to edit by hand).
#include <nlohmann/json.hpp>

#include "hooke/model.hpp"
#include "hooke/scene.hpp"

namespace hooke {

using nlohmann::json;

namespace {
json vec(const Vec3& a) { return json::array({a[0], a[1], a[2]}); }
bool is_zero(const Vec3& a) { return a[0] == 0 && a[1] == 0 && a[2] == 0; }
template <class P>
json plane_json(const P& pl) {
    return {{"point", vec(pl.point)}, {"normal", vec(pl.normal)}, {"reach", pl.reach},
            {"strength", pl.strength}, {"friction", pl.friction}, {"damping", pl.damping}};
}
}  // namespace

json plane_to_json(const PlaneSpec& plane) { return plane_json(plane); }
json plane_to_json(const Plane& plane) { return plane_json(plane); }

json issues_to_json(const std::vector<Issue>& issues, const std::string& prefix) {
    json out = json::array();
    for (const Issue& i : issues) out.push_back({{"pointer", prefix + i.pointer}, {"message", i.message}});
    return out;
}

json scene_to_json(const SceneSpec& spec) {
    json doc = json::object();
    if (!spec.name.empty()) doc["name"] = spec.name;
    if (!spec.description.empty()) doc["description"] = spec.description;
    doc["gravity"] = vec(spec.gravity);

    bool uniform = !spec.springs.empty();
    for (const auto& s : spec.springs)
        uniform = uniform && s.k == spec.springs.front().k && s.c == spec.springs.front().c;
    if (uniform) doc["defaults"] = {{"k", spec.springs.front().k}, {"c", spec.springs.front().c}};

    json parts = json::array();
    for (const auto& p : spec.particles) {
        json pj = {{"id", p.id}, {"x", vec(p.x)}, {"m", p.m}};
        if (!is_zero(p.v)) pj["v"] = vec(p.v);
        if (p.pinned) pj["pinned"] = true;
        parts.push_back(std::move(pj));
    }
    doc["particles"] = std::move(parts);

    json springs = json::array();
    for (std::size_t i = 0; i < spec.springs.size(); ++i) {
        const SpringSpec& s = spec.springs[i];
        json sj = json::object();
        // "s<index>" is what a spring without an id gets back when the file is read
        if (!s.id.empty() && s.id != "s" + std::to_string(i)) sj["id"] = s.id;
        sj["a"] = spec.particles[s.a].id;
        sj["b"] = spec.particles[s.b].id;
        if (!uniform) {
            sj["k"] = s.k;
            sj["c"] = s.c;
        }
        if (s.rest) sj["rest"] = *s.rest;
        if (s.rigid >= 0) sj["rigid"] = s.rigid == 1;
        springs.push_back(std::move(sj));
    }
    doc["springs"] = std::move(springs);

    if (!spec.planes.empty()) {
        json planes = json::array();
        for (const auto& pl : spec.planes) planes.push_back(plane_to_json(pl));
        doc["planes"] = std::move(planes);
    }
    if (!spec.roles.empty()) doc["roles"] = spec.roles;
    json integ = {{"name", spec.integrator.name}, {"dt", spec.integrator.dt}};
    if (!spec.integrator.options.empty()) integ["options"] = spec.integrator.options;
    for (const auto& [key, word] : spec.integrator.text_options) integ["options"][key] = word;
    if (spec.integrator.constraints.mode != ConstraintSelection::Mode::unset)
        integ["options"]["constraints"] = json::parse(constraint_selection_text(spec.integrator.constraints));
    doc["integrator"] = std::move(integ);
    return doc;
}

std::string scene_to_json_text(const SceneSpec& spec, int indent) { return scene_to_json(spec).dump(indent); }

}  // namespace hooke
