/// embind class `Controller`: hooke::Controller (docs/protocol.md) for the browser: the page's worker,
/// the sweep's worker and the node tests all drive the simulation through it. The worker is a
/// transport like the server: it feeds message text to handle(), wall time to advance(), and
/// posts the returned events and frames to the page. Lessons are bundled in the page and registered
/// with addLesson() so `{"type":"load","lesson":"02-top"}` works offline.
#include "protocol_bridge.hpp"

#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hooke/controller.hpp"

namespace hooke::web {
namespace {

using emscripten::val;

/// The limits of the page's own worker. It serves one client, the page, whose messages are the
/// user's own scenes (a file opened, a lattice generated), so a message may be as large as a
/// scene within the scene limits gets: a lattice of 20 cells per edge (108,860 springs) is about
/// 7 MB of JSON. The server keeps its 1 MiB default (hooke-server --max-message-bytes).
ControllerLimits worker_limits() {
    ControllerLimits l;
    l.max_message_bytes = std::size_t(64) << 20;
    return l;
}

class WorkerController {
public:
    WorkerController() : controller_(worker_limits(), [this](const std::string& id) { return find(id); }, "worker") {}

    void add_lesson(const std::string& id, const std::string& scene, const std::string& md, const std::string& expected,
                    const std::string& lesson_json) {
        lessons_[id] = LessonFiles{id, scene, md, expected, lesson_json};
    }

    /// One client message -> {reply: [text], broadcast: [text], frame: bool, subscribe: {rate_hz, strains} | null}.
    val handle(const std::string& text) { return to_js(controller_.handle(text, Role::solo)); }
    val advance(double wall_seconds) { return to_js(controller_.advance(wall_seconds)); }

    /// Encode the current state; the view is valid until the next frame() call (copy it to post).
    val frame(double send_ms, bool strains) {
        controller_.encode_frame(buffer_, send_ms, strains);
        return val(emscripten::typed_memory_view(buffer_.size(), buffer_.data()));
    }

    std::string hello() const { return event_text(controller_.hello(Role::solo)); }
    int status() const { return static_cast<int>(controller_.status()); }
    bool loaded() const { return controller_.loaded(); }
    /// State hash of the current state as 16 hex digits ("" when nothing is loaded).
    std::string hash() const {
        const Simulation* s = controller_.simulation();
        return s ? hash_hex(s->hash()) : "";
    }
    double time() const {
        const Simulation* s = controller_.simulation();
        return s ? s->state().t : 0.0;
    }
    /// Largest |x_i - y_i| over all coordinates against another session of the same model, in
    /// double precision (frames carry float32) [m]; +inf when either is empty or the sizes differ.
    /// The speed-vs-accuracy sweep measures its errors with it.
    double max_position_difference(const WorkerController& other) const {
        const Simulation* a = controller_.simulation();
        const Simulation* b = other.controller_.simulation();
        if (!a || !b || a->state().x.size() != b->state().x.size()) return std::numeric_limits<double>::infinity();
        double worst = 0;
        for (std::size_t i = 0; i < a->state().x.size(); ++i)
            worst = std::fmax(worst, std::fabs(a->state().x[i] - b->state().x[i]));
        return worst;
    }

private:
    std::optional<LessonFiles> find(const std::string& id) const {
        auto it = lessons_.find(id);
        if (it == lessons_.end()) return std::nullopt;
        return it->second;
    }

    /// The events as JSON text: the worker posts them to the page as they are.
    static val texts(const std::vector<nlohmann::json>& v) {
        val a = val::array();
        for (std::size_t i = 0; i < v.size(); ++i) a.set(i, val(event_text(v[i])));
        return a;
    }

    static val to_js(const Reply& r) {
        val o = val::object();
        o.set("reply", texts(r.reply));
        o.set("broadcast", texts(r.broadcast));
        o.set("frame", val(r.frame));
        if (r.subscribe) {
            val s = val::object();
            s.set("rate_hz", val(r.subscribe->rate_hz));
            s.set("strains", val(r.subscribe->strains));
            o.set("subscribe", s);
        } else {
            o.set("subscribe", val::null());
        }
        return o;
    }

    std::map<std::string, LessonFiles> lessons_;  // declared before controller_: its resolver reads it
    Controller controller_;
    std::vector<std::uint8_t> buffer_;
};

}  // namespace

void register_protocol_bindings() {
    emscripten::class_<WorkerController>("Controller")
        .constructor<>()
        .function("addLesson", &WorkerController::add_lesson)
        .function("handle", &WorkerController::handle)
        .function("advance", &WorkerController::advance)
        .function("frame", &WorkerController::frame)
        .function("hello", &WorkerController::hello)
        .function("status", &WorkerController::status)
        .function("loaded", &WorkerController::loaded)
        .function("hash", &WorkerController::hash)
        .function("time", &WorkerController::time)
        .function("maxPositionDifference", &WorkerController::max_position_difference);
}

}  // namespace hooke::web
