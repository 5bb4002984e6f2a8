#pragma once
// The benchmarks' hanging lattice (bench/wasm_bench.cjs's, in C++): (n+1)^3 particles of 0.1 kg,
// spacing 0.1 m, 13 neighbours each (edges, face and body diagonals), k = 1e4, c = 0.1, the top
// face pinned. Under gravity it sags and rings.
#include <cstddef>
#include <cstdio>
#include <string>

#include "hooke/scene.hpp"

namespace hooke::bench {

inline SceneSpec hanging_lattice(int n) {
    SceneSpec s;
    s.name = "lattice " + std::to_string(n);
    const double a = 0.1;
    auto id = [n](int i, int j, int l) { return std::size_t((i * (n + 1) + j) * (n + 1) + l); };
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            for (int l = 0; l <= n; ++l) {
                char name[24];
                std::snprintf(name, sizeof name, "p%zu", id(i, j, l));
                s.particles.push_back({name, {i * a, j * a, l * a}, {0, 0, 0}, 0.1, l == n});
            }
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            for (int l = 0; l <= n; ++l)
                for (int di = -1; di <= 1; ++di)
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int dl = -1; dl <= 1; ++dl) {
                            const int first = di != 0 ? di : (dj != 0 ? dj : dl);
                            if (first != 1) continue;
                            const int I = i + di, J = j + dj, L = l + dl;
                            if (I < 0 || J < 0 || L < 0 || I > n || J > n || L > n) continue;
                            SpringSpec sp;
                            sp.a = id(i, j, l);
                            sp.b = id(I, J, L);
                            sp.k = 1e4;
                            sp.c = 0.1;
                            s.springs.push_back(sp);
                        }
    return s;
}

}  // namespace hooke::bench
