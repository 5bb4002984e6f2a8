#pragma once
// Shared helpers of the accuracy suite: compiled lesson scenes and event location on a rigid body.
#include <cmath>
#include <functional>
#include <numbers>

#include "hooke/generators.hpp"
#include "hooke/model.hpp"
#include "hooke/rigid.hpp"

namespace hooke::test {

struct Compiled {
    hooke::SceneSpec spec;
    hooke::Model model;
    hooke::State state;
};

inline Compiled compiled(hooke::SceneSpec spec) {
    Compiled c{std::move(spec), {}, {}};
    c.model = hooke::compile(c.spec);
    c.state = hooke::initial_state(c.spec, c.model);
    return c;
}

/// Times of the first `count` sign changes of g along the rigid motion after t_start, each
/// located by bisection to `tol` [s] on copies of the body.
inline std::vector<double> crossings(hooke::RigidBody body, const std::function<double(const hooke::RigidBody&)>& g,
                                     int count, double scan_dt, double t_start, double tol = 1e-11) {
    std::vector<double> out;
    body.advance_to(t_start);
    double gp = g(body);
    while (static_cast<int>(out.size()) < count) {
        hooke::RigidBody prev = body;
        body.advance_to(body.time() + scan_dt);
        const double gv = g(body);
        if (gp * gv < 0) {
            double lo = prev.time(), hi = body.time();
            while (hi - lo > tol) {
                const double mid = 0.5 * (lo + hi);
                hooke::RigidBody c = prev;
                c.advance_to(mid);
                if (g(c) * gp > 0) lo = mid; else hi = mid;
            }
            out.push_back(0.5 * (lo + hi));
        }
        gp = gv;
    }
    return out;
}

inline hooke::Vec3 mat_vec(const hooke::Mat3& m, const hooke::Vec3& v) {
    return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

}  // namespace hooke::test
