// libFuzzer harness: scene JSON parse + compile (+ one step when it compiles). Any crash,
// sanitizer report or exception other than SceneError is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hooke/model.hpp"
#include "hooke/scene.hpp"
#include "hooke/simulation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    hooke::Limits limits;
    limits.max_particles = 256;
    limits.max_springs = 2048;
    (void)hooke::validate_scene(text, limits);
    try {
        hooke::SceneSpec spec = hooke::parse_scene(text, limits);
        hooke::Model model = hooke::compile(spec, limits);
        hooke::Simulation sim(std::move(spec), limits);
        sim.step(3);
        (void)sim.diagnostics();
        (void)hooke::scene_to_json_text(sim.spec());
    } catch (const hooke::SceneError&) {
        // rejected with a message: fine
    }
    return 0;
}
