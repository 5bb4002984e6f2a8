// libFuzzer harness: WebSocket message handling. The input is split at newlines into messages
// sent to one Controller (the lesson "01-fuzz" resolves to a 3-particle scene), alternating roles
// and advancing time; every reply must be JSON and every frame must decode. A line that starts
// with {"format" is read as a saved session (Controller::restore_saved); every 8th message the
// session is saved and restored; when the restore is accepted it must give the same state hash.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"

namespace {
const char* kScene = R"({"name":"fuzz","particles":[{"id":"a","x":[0,0,0],"pinned":true},
{"id":"b","x":[1,0,0],"m":0.5},{"id":"c","x":[0,1,0],"m":0.5}],
"springs":[{"a":"a","b":"b","k":1000,"c":1},{"a":"b","b":"c","k":1000},{"a":"a","b":"c","k":1000}],
"integrator":{"name":"rk4","dt":0.001}})";

void check_reply(const hooke::Reply& r) {
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const nlohmann::json& e : *list) {
            // what a transport sends: the text must read back as the same kind of event
            auto j = nlohmann::json::parse(hooke::event_text(e), nullptr, false);
            if (j.is_discarded() || !j.is_object() || !j.contains("type")) __builtin_trap();
        }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    hooke::ControllerLimits limits;
    limits.scene.max_particles = 64;
    limits.scene.max_springs = 512;
    limits.max_step_n = 200;
    limits.max_steps_per_advance = 200;
    limits.max_message_bytes = 4096;
    limits.defer_steps = size % 2 == 1;  // the server's deferred steps, and the wasm worker's immediate ones
    hooke::Controller c(limits, [](const std::string& id) -> std::optional<hooke::LessonFiles> {
        if (id == "01-fuzz") return hooke::LessonFiles{id, kScene, "# Fuzz", ""};
        return std::nullopt;
    });
    // No preload: loading costs milliseconds (compile + stability advisor), so inputs that never
    // load run fast and the seeds (which start with {"type":"load","lesson":"01-fuzz"}) cover the rest.
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    std::size_t pos = 0;
    int i = 0;
    std::vector<std::uint8_t> frame;
    while (pos <= all.size() && i < 16) {
        std::size_t end = all.find('\n', pos);
        if (end == std::string_view::npos) end = all.size();
        const hooke::Role role = (i % 5 == 4) ? hooke::Role::viewer : hooke::Role::solo;
        const std::string_view line = all.substr(pos, end - pos);
        if (line.rfind("{\"format\"", 0) == 0) {
            // A saved session as the class store reads it back: any document, checked, never a crash.
            const auto doc = nlohmann::json::parse(line, nullptr, false);
            if (!doc.is_discarded()) check_reply(c.restore_saved(doc));
        } else {
            check_reply(c.handle(line, role));
        }
        if (i % 8 == 7) {
            // saved() always reads back, to the same state (bit for bit).
            const nlohmann::json doc = c.saved();
            if (!doc.is_null()) {
                const std::uint64_t h = c.simulation()->hash();
                const hooke::Reply r = c.restore_saved(nlohmann::json::parse(hooke::event_text(doc)));
                check_reply(r);
                // Accepted (a state that is not finite, after a blow-up, is refused): the same state.
                if (r.reply.empty() && c.simulation()->hash() != h) __builtin_trap();
            }
        }
        check_reply(c.advance(0.004 * (i % 3)));
        c.encode_frame(frame, 0.0, (i & 1) != 0);
        if (!hooke::decode_frame(frame.data(), frame.size())) __builtin_trap();
        pos = end + 1;
        ++i;
    }
    return 0;
}
