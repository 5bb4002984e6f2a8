// Hand-ins in the hub: read on the io thread, re-run on a worker, answered to the student and the
// teacher, recorded in ClassRecords (docs/protocol.md "Hand-ins").
#include <nlohmann/json.hpp>

#include "hooke/model.hpp"
#include "log.hpp"
#include "session_hub.hpp"

namespace hooke::server {

using nlohmann::json;

namespace {
/// Wall time one hand-in's re-run may take [s] (beside the --max-run-work budget).
constexpr double handin_max_seconds = 20;

json handin_event(std::uint64_t id, const std::string& student, const HandinRequest& q, const HandinResult* r) {
    json e = {{"type", "handin"}, {"id", id}, {"student", student}, {"answer", q.answer}, {"quantity", q.quantity},
              {"value", q.value}, {"steps", q.steps}, {"status", r ? (r->verified ? "verified" : "not_verified") : "checking"}};
    if (r) {
        e["verified"] = r->verified;
        e["computed"] = r->computed_ok ? json(r->computed) : json(nullptr);
        e["computed_hash"] = r->computed_hash;
        e["reason"] = r->reason;
    }
    return e;
}
}  // namespace

void SessionHub::handin(Client& c, ClassRoom& room, const Message& m) {
    const json* req = m.req();
    HandinRequest h;
    try {
        h = read_handin(m.msg, opt_.max_run_steps, [this](const std::string& id) -> std::optional<std::string> {
            auto l = lessons_.get(id);
            if (!l) return std::nullopt;
            return l->scene_json;
        });
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        return error(c, "invalid", what.substr(0, what.find(':')), what, req);
    }
    if (room.handin_clients.count(c.id))
        return error(c, "busy", "", "your previous hand-in is still being checked; wait for its answer", req);
    if (handins_in_flight_ >= std::max<std::size_t>(1, opt_.work_threads) * 2)
        return error(c, "busy", "", "the server is checking other hand-ins; try again in a few seconds", req);
    std::optional<std::uint64_t> id = records_ ? records_->add_handin(room.code, c.name, h) : std::optional<std::uint64_t>(0);
    if (!id) return error(c, "limit", "", "class " + room.code + " has its limit of " + std::to_string(opt_.max_handins) + " hand-ins", req);
    if (records_) records_->log(room.code, "handin", c.name, h.answer);
    json ack = handin_event(*id, c.name, h, nullptr);
    if (req) ack["req"] = *req;
    c.send_text(event_text(ack));
    if (Client* t = room_client(room.teacher)) t->send_text(event_text(handin_event(*id, c.name, h, nullptr)));
    room.handin_clients.insert(c.id);
    ++handins_in_flight_;
    Limits limits;
    limits.max_particles = opt_.max_particles;
    limits.max_springs = opt_.max_springs;
    const double max_work = opt_.max_run_work;
    const std::string code = room.code;
    const std::uint64_t client = c.id, hid = *id;
    const std::string student = c.name;
    auto job = [this, h = std::move(h), limits, max_work, code, client, hid, student]() {
        HandinResult r = verify_handin(h, limits, max_work, handin_max_seconds);
        if (!post_io_) return handin_done(code, hid, client, student, r);
        post_io_([this, code, hid, client, student, r]() { handin_done(code, hid, client, student, r); });
    };
    if (!post_io_) return job();
    pool_->submit(std::move(job));
}

void SessionHub::handin_done(const std::string& code, std::uint64_t id, std::uint64_t client, const std::string& student,
                             const HandinResult& r) {
    if (handins_in_flight_ > 0) --handins_in_flight_;
    if (records_) records_->set_result(code, id, r);
    auto room = rooms_.find(code);
    if (room == rooms_.end()) return;
    room->second.handin_clients.erase(client);
    Client* c = room_client(client);
    if (c && c->room != code) c = nullptr;  // it left the class meanwhile
    json e = {{"type", "handin"}, {"id", id}, {"student", student}, {"status", r.verified ? "verified" : "not_verified"},
              {"verified", r.verified}, {"computed", r.computed_ok ? json(r.computed) : json(nullptr)},
              {"computed_hash", r.computed_hash}, {"reason", r.reason}, {"steps", r.steps}};
    if (!opt_.quiet)
        log_line("class", code + " hand-in " + std::to_string(id) + (r.verified ? " verified" : " not verified") + " in " +
                              std::to_string(r.seconds) + " s");
    if (c) c->send_text(event_text(e));
    if (Client* t = room_client(room->second.teacher)) t->send_text(event_text(e));
}

}  // namespace hooke::server
