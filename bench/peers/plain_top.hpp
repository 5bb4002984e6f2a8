#pragma once
// The plain C++ peer: the same spring model written as a student would write it (array of
// structs, a Vec3 with operators, one function per integrator step, forces recomputed inside it).
// Only the scene's particles, springs and gravity are read (no planes). Compiled at -O2.
#include <vector>

#include "hooke/scene.hpp"

namespace peer {

struct Vec3 {
    double x = 0, y = 0, z = 0;
};

struct Particle {
    Vec3 pos, vel;
    double mass = 1;
    bool pinned = false;
};

struct Spring {
    int a = 0, b = 0;
    double k = 0, c = 0, rest = 0;
};

struct PlainModel {
    std::vector<Particle> particles;
    std::vector<Spring> springs;
    Vec3 gravity;
};

PlainModel from_scene(const hooke::SceneSpec& spec);
void step_rk4(PlainModel& m, double dt);
void step_verlet(PlainModel& m, double dt);

}  // namespace peer
