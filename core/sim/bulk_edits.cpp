// Bulk edits (set_springs, set_particles) and plane edits (set_plane): validated first with
// pointers into the edit message, then applied to the scene in one install, so a bulk edit of the
// top's 37 springs costs one compile and either all of it happens or none.
#include <cmath>

#include "hooke/simulation.hpp"
#include "scenes/json_reader.hpp"

namespace hooke {

namespace {
using detail::fmt_num;
[[noreturn]] void reject(const std::string& pointer, const std::string& message) { throw SceneError(pointer, message); }
void positive(const char* ptr, const std::optional<double>& x) {
    if (x && (!std::isfinite(*x) || !(*x > 0))) reject(ptr, "must be > 0, got " + fmt_num(*x));
}
void non_negative(const char* ptr, const std::optional<double>& x) {
    if (x && (!std::isfinite(*x) || !(*x >= 0))) reject(ptr, "must be >= 0, got " + fmt_num(*x));
}
}  // namespace

void Simulation::set_springs(const std::vector<std::size_t>& indices, std::optional<double> k, std::optional<double> c,
                             std::optional<double> scale_k, std::optional<double> scale_c) {
    if (k && scale_k) reject("/scale_k", "give k or scale_k, not both");
    if (c && scale_c) reject("/scale_c", "give c or scale_c, not both");
    if (!k && !c && !scale_k && !scale_c) reject("", "nothing to set: give k, c, scale_k or scale_c");
    positive("/k", k);
    non_negative("/c", c);
    positive("/scale_k", scale_k);
    non_negative("/scale_c", scale_c);
    for (std::size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= spec_.springs.size())
            reject("/ids/" + std::to_string(i), "no spring " + std::to_string(indices[i]) + " (" +
                                                     std::to_string(spec_.springs.size()) + " springs)");
    // the scaled values must stay valid numbers too
    for (std::size_t i = 0; i < indices.size(); ++i) {
        const std::size_t s = indices[i];
        if (scale_k && !(std::isfinite(model_.spring_k[s] * *scale_k) && model_.spring_k[s] * *scale_k > 0))
            reject("/scale_k", "spring " + model_.spring_ids[s] + "'s k would be " + fmt_num(model_.spring_k[s] * *scale_k));
    }
    edit_spec(
        [&](SceneSpec& spec) {
            for (std::size_t s : indices) {
                auto& sp = spec.springs[s];
                if (k) sp.k = *k;
                if (scale_k) sp.k = model_.spring_k[s] * *scale_k;
                if (c) sp.c = *c;
                if (scale_c) sp.c = model_.spring_c[s] * *scale_c;
            }
        },
        "springs");
}

void Simulation::set_particles(const std::vector<std::string>& ids, std::optional<double> m,
                               std::optional<double> scale_m, std::optional<bool> pinned) {
    if (m && scale_m) reject("/scale_m", "give m or scale_m, not both");
    if (!m && !scale_m && !pinned) reject("", "nothing to set: give m, scale_m or pinned");
    positive("/m", m);
    positive("/scale_m", scale_m);
    std::vector<std::size_t> scene(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
        auto at = spec_.find(ids[i]);
        if (!at) reject("/ids/" + std::to_string(i), "no particle with id '" + ids[i] + "'");
        scene[i] = *at;
    }
    edit_spec(
        [&](SceneSpec& spec) {
            for (std::size_t i : scene) {
                auto& p = spec.particles[i];
                const std::size_t j = model_.model_index[i];
                if (m) p.m = *m;
                if (scale_m) p.m = model_.mass[j] * *scale_m;
                if (pinned && *pinned != p.pinned) {
                    p.pinned = *pinned;
                    if (*pinned) {  // held where it is now
                        p.v = {0, 0, 0};
                        p.x = {state_.x[3 * j], state_.x[3 * j + 1], state_.x[3 * j + 2]};
                    }
                }
            }
        },
        "particles");
}

void Simulation::set_plane(std::size_t index, const PlaneEdit& e) {
    if (index >= spec_.planes.size())
        reject("/index", "no plane " + std::to_string(index) + " (" + std::to_string(spec_.planes.size()) + " planes)");
    non_negative("/friction", e.friction);
    positive("/strength", e.strength);
    non_negative("/damping", e.damping);
    positive("/reach", e.reach);
    if (e.normal) {
        const Vec3& n = *e.normal;
        for (int i = 0; i < 3; ++i)
            if (!std::isfinite(n[i])) reject("/normal/" + std::to_string(i), "must be a finite number, got " + fmt_num(n[i]));
        if (!(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0)) reject("/normal", "must not be the zero vector");
    }
    if (e.point)
        for (int i = 0; i < 3; ++i)
            if (!std::isfinite((*e.point)[i])) reject("/point/" + std::to_string(i), "must be a finite number, got " + fmt_num((*e.point)[i]));
    {  // no free particle where it is now may end up inside the plane's barrier
        const PlaneSpec& old = spec_.planes[index];
        Vec3 n = e.normal.value_or(old.normal);
        const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (double& c : n) c /= len;
        const Vec3 pt = e.point.value_or(old.point);
        const double reach = e.reach.value_or(old.reach);
        for (std::size_t q = 0; q < model_.n_free; ++q) {
            const double* x = &state_.x[3 * q];
            const double d = (x[0] - pt[0]) * n[0] + (x[1] - pt[1]) * n[1] + (x[2] - pt[2]) * n[2];
            if (d < reach / 10)
                reject(e.normal ? "/normal" : e.point ? "/point" : "/reach",
                       "would put particle '" + model_.ids[q] + "' inside the plane's barrier (distance " + fmt_num(d) +
                           " m < reach/10 = " + fmt_num(reach / 10) + " m)");
        }
    }
    edit_spec(
        [&](SceneSpec& spec) {
            auto& pl = spec.planes[index];
            if (e.friction) pl.friction = *e.friction;
            if (e.strength) pl.strength = *e.strength;
            if (e.damping) pl.damping = *e.damping;
            if (e.reach) pl.reach = *e.reach;
            if (e.normal) pl.normal = *e.normal;
            if (e.point) pl.point = *e.point;
        },
        "plane");
}

}  // namespace hooke
