// Hand-in records as JSON (the class store's copy, server/class_records_store.cpp) and a class's
// records read back at start. A stored record is hostile input: every field is checked for its
// type and for the size the server itself accepts (read_handin's limits).
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "class_store.hpp"
#include "handins.hpp"
#include "hooke/json_guard.hpp"

namespace hooke::server {

using nlohmann::json;

json handin_record_json(const HandinRecord& h) {
    const HandinRequest& q = h.request;
    const HandinResult& r = h.result;
    json j = {{"id", h.id}, {"time_ms", h.time_ms}, {"student", h.student}, {"answer", q.answer},
              {"quantity", q.quantity}, {"value", q.value}, {"lesson", q.lesson}, {"steps", q.steps},
              {"analysis", q.analysis}, {"checked", h.checked}};
    if (q.dt) j["dt"] = *q.dt;
    if (q.integrator) j["integrator"] = *q.integrator;
    if (q.hash) j["hash"] = *q.hash;
    if (h.checked)
        j["result"] = {{"verified", r.verified}, {"computed_ok", r.computed_ok}, {"computed", r.computed},
                       {"computed_hash", r.computed_hash}, {"reason", r.reason}, {"steps", r.steps},
                       {"seconds", r.seconds}};
    return j;
}

namespace {
[[noreturn]] void bad(const std::string& pointer, const std::string& message) {
    throw std::invalid_argument(pointer + ": " + message);
}

std::string str(const json& j, const char* key, std::size_t max, const std::string& at) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_string()) bad(at + "/" + key, "must be a string");
    const std::string& s = it->get_ref<const std::string&>();
    if (s.size() > max) bad(at + "/" + key, "longer than " + std::to_string(max) + " bytes");
    return s;
}

double num(const json& j, const char* key, const std::string& at) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>())) bad(at + "/" + key, "must be a finite number");
    return it->get<double>();
}

std::uint64_t count(const json& j, const char* key, const std::string& at) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number_unsigned()) bad(at + "/" + key, "must be a whole number >= 0");
    return it->get<std::uint64_t>();
}

bool flag(const json& j, const char* key, const std::string& at) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_boolean()) bad(at + "/" + key, "must be true or false");
    return it->get<bool>();
}
}  // namespace

HandinRecord handin_record_from_json(const json& j) {
    if (!j.is_object()) bad("", "must be an object");
    HandinRecord h;
    h.id = count(j, "id", "");
    if (!j.contains("time_ms") || !j["time_ms"].is_number_integer()) bad("/time_ms", "must be an integer");
    h.time_ms = j["time_ms"].get<std::int64_t>();
    h.student = str(j, "student", 256, "");
    HandinRequest& q = h.request;
    q.answer = str(j, "answer", 500, "");
    q.quantity = str(j, "quantity", 64, "");
    q.value = num(j, "value", "");
    q.lesson = str(j, "lesson", 64, "");
    q.steps = count(j, "steps", "");
    q.analysis = str(j, "analysis", 32, "");
    if (j.contains("dt")) q.dt = num(j, "dt", "");
    if (j.contains("integrator")) q.integrator = str(j, "integrator", 64, "");
    if (j.contains("hash")) q.hash = str(j, "hash", 16, "");
    h.checked = flag(j, "checked", "");
    if (h.checked) {
        auto it = j.find("result");
        if (it == j.end() || !it->is_object()) bad("/result", "required when checked");
        const json& r = *it;
        h.result.verified = flag(r, "verified", "/result");
        h.result.computed_ok = flag(r, "computed_ok", "/result");
        h.result.computed = num(r, "computed", "/result");
        h.result.computed_hash = str(r, "computed_hash", 16, "/result");
        h.result.reason = str(r, "reason", 1024, "/result");
        h.result.steps = count(r, "steps", "/result");
        h.result.seconds = num(r, "seconds", "/result");
    }
    return h;
}

std::string ClassRecords::restore(const StoredRecords& r) {
    using namespace std::chrono;
    std::string problems;
    Entry e;
    e.token_hash = r.token_hash;
    e.expires = system_clock::time_point(duration_cast<system_clock::duration>(milliseconds(r.expires_ms)));
    if (r.ended_ms >= 0) e.ended = system_clock::time_point(duration_cast<system_clock::duration>(milliseconds(r.ended_ms)));
    e.log_dropped = static_cast<std::size_t>(r.log_dropped);
    std::vector<std::uint64_t> unfinished;
    for (const auto& stored : r.handins) {
        try {
            HandinRecord h = handin_record_from_json(parse_json_guarded(stored.record, 16384));
            if (h.id != static_cast<std::uint64_t>(stored.id)) bad("/id", "differs from the row's id");
            if (!h.checked) {
                // Its check was running when the server stopped; the run's scene is not kept.
                h.checked = true;
                h.result = HandinResult{};
                h.result.steps = h.request.steps;
                h.result.reason = "not checked: the server restarted during its check; hand it in again";
                unfinished.push_back(h.id);
            }
            e.next_id = std::max(e.next_id, h.id + 1);
            e.handins.push_back(std::move(h));
        } catch (const std::exception& ex) {
            problems += (problems.empty() ? "" : "; ") + std::string("hand-in ") + std::to_string(stored.id) +
                        " refused (" + ex.what() + ")";
        }
    }
    for (const auto& line : r.log) {
        e.log.push_back({line.time_ms, line.kind, line.student, line.detail});
        e.next_seq = std::max<std::uint64_t>(e.next_seq, static_cast<std::uint64_t>(std::max<long long>(0, line.seq)) + 1);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (store_)
        for (std::uint64_t id : unfinished)
            for (const auto& h : e.handins)
                if (h.id == id) store_->records_handin(r.code, static_cast<long long>(id), handin_record_json(h).dump());
    classes_[r.code] = std::move(e);
    return problems;
}

}  // namespace hooke::server
