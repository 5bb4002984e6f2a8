// Hand-ins re-run on a worker, and the per-class records (hand-ins, activity log) with their CSV.
#include "handins.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <stdexcept>

#include "hooke/model.hpp"
#include "hooke/observables.hpp"
#include "hooke/simulation.hpp"
#include "class_store.hpp"
#include "digest.hpp"
#include "secure_random.hpp"

namespace hooke::server {

using nlohmann::json;

std::int64_t now_ms() {
    using namespace std::chrono;
    return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

namespace {

[[noreturn]] void bad(const std::string& pointer, const std::string& message) {
    throw std::invalid_argument(pointer + ": " + message);
}

double diagnostic_value(const Diagnostics& d, const std::string& q) {
    if (q == "t") return d.t;
    if (q == "kinetic") return d.kinetic;
    if (q == "spring") return d.spring;
    if (q == "gravity") return d.gravity;
    if (q == "contact") return d.contact;
    if (q == "dissipated") return d.dissipated;
    if (q == "total") return d.total;
    if (q == "px") return d.momentum[0];
    if (q == "py") return d.momentum[1];
    if (q == "pz") return d.momentum[2];
    if (q == "Lx") return d.angular_momentum[0];
    if (q == "Ly") return d.angular_momentum[1];
    if (q == "Lz") return d.angular_momentum[2];
    if (q == "comx") return d.com[0];
    if (q == "comy") return d.com[1];
    if (q == "comz") return d.com[2];
    if (q == "max_strain") return d.max_strain;
    throw std::invalid_argument("unknown diagnostic " + q);
}

std::string iso_time(std::int64_t ms) {
    const std::time_t s = static_cast<std::time_t>(ms / 1000);
    std::tm tm{};
    gmtime_r(&s, &tm);
    char buf[80];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                  tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
    return buf;
}

bool printable_text(const std::string& s) {
    for (unsigned char c : s)
        if (c < 0x20 || c == 0x7F) return false;
    return true;
}

}  // namespace

const std::vector<std::string>& handin_diagnostics() {
    static const std::vector<std::string> names = {"t",  "kinetic", "spring", "gravity", "contact", "dissipated",
                                                   "total", "px", "py", "pz", "Lx", "Ly", "Lz", "comx", "comy",
                                                   "comz", "max_strain"};
    return names;
}

HandinRequest read_handin(const json& msg, std::size_t max_steps,
                          const std::function<std::optional<std::string>(const std::string&)>& lesson_scene) {
    HandinRequest h;
    auto text = [&](const json& obj, const char* key, const std::string& pointer, std::size_t max, bool required) {
        auto it = obj.find(key);
        if (it == obj.end()) {
            if (required) bad(pointer, "required");
            return std::string();
        }
        if (!it->is_string()) bad(pointer, "must be a string");
        const std::string& s = it->get_ref<const std::string&>();
        if (s.size() > max) bad(pointer, "longer than " + std::to_string(max) + " bytes");
        if (!printable_text(s)) bad(pointer, "holds a control character");
        return s;
    };
    h.answer = text(msg, "answer", "/answer", 500, true);
    h.quantity = text(msg, "quantity", "/quantity", 64, true);
    auto v = msg.find("value");
    if (v == msg.end()) bad("/value", "required, the student's measured value");
    if (!v->is_number() || !std::isfinite(v->get<double>())) bad("/value", "must be a finite number");
    h.value = v->get<double>();
    auto r = msg.find("run");
    if (r == msg.end() || !r->is_object()) bad("/run", "required, {scene | lesson, steps, dt, integrator, analysis, hash}");
    for (auto it = r->begin(); it != r->end(); ++it) {
        static const std::vector<std::string> known = {"scene", "lesson", "steps", "dt", "integrator", "analysis", "hash"};
        if (std::find(known.begin(), known.end(), it.key()) == known.end()) bad("/run/" + it.key(), "unknown field");
    }
    const bool has_scene = r->contains("scene"), has_lesson = r->contains("lesson");
    if (has_scene == has_lesson) bad("/run", "give exactly one of \"scene\" or \"lesson\"");
    if (has_scene) {
        if (!(*r)["scene"].is_object()) bad("/run/scene", "must be a scene object");
        h.scene_text = (*r)["scene"].dump();
    } else {
        h.lesson = text(*r, "lesson", "/run/lesson", 64, true);
        auto s = lesson_scene(h.lesson);
        if (!s) bad("/run/lesson", "no lesson " + h.lesson);
        h.scene_text = *s;
    }
    auto st = r->find("steps");
    if (st == r->end() || !st->is_number_integer() || st->get<std::int64_t>() < 1)
        bad("/run/steps", "required, a whole number of steps >= 1");
    if (st->get<std::int64_t>() > static_cast<std::int64_t>(max_steps))
        bad("/run/steps", std::to_string(st->get<std::int64_t>()) + " steps, at most " + std::to_string(max_steps) + " (--max-run-steps)");
    h.steps = st->get<std::uint64_t>();
    if (auto d = r->find("dt"); d != r->end()) {
        if (!d->is_number() || !(d->get<double>() > 0) || !std::isfinite(d->get<double>())) bad("/run/dt", "must be a number > 0");
        h.dt = d->get<double>();
    }
    if (r->contains("integrator")) h.integrator = text(*r, "integrator", "/run/integrator", 64, true);
    h.analysis = text(*r, "analysis", "/run/analysis", 32, false);
    if (r->contains("hash")) {
        std::string hs = text(*r, "hash", "/run/hash", 16, true);
        if (hs.size() != 16 || hs.find_first_not_of("0123456789abcdef") != std::string::npos)
            bad("/run/hash", "must be 16 lower-case hex digits (the frame's state hash)");
        h.hash = hs;
    }
    const auto& diags = handin_diagnostics();
    if (h.analysis.empty() && std::find(diags.begin(), diags.end(), h.quantity) == diags.end())
        bad("/quantity", "\"" + h.quantity + "\" is not a diagnostic (t, kinetic, spring, gravity, contact, dissipated, total, "
                         "px, py, pz, Lx, Ly, Lz, comx, comy, comz, max_strain); name an observable with run.analysis");
    return h;
}

HandinResult verify_handin(const HandinRequest& h, const Limits& limits, double max_work, double max_seconds) {
    HandinResult out;
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    try {
        SceneSpec spec = parse_scene(h.scene_text, limits);
        if (h.dt) spec.integrator.dt = *h.dt;
        if (h.integrator) spec.integrator.name = *h.integrator;
        Simulation sim(spec, limits);
        const double elements = static_cast<double>(sim.model().n + sim.model().n_springs());
        const double work = static_cast<double>(h.steps) * elements * (h.analysis.empty() ? 1.0 : 2.0);
        if (work > max_work) {
            out.reason = "run too large: steps x (particles + springs) = " + std::to_string(work) + " exceeds " +
                         std::to_string(max_work) + " (--max-run-work)";
            return out;
        }
        std::uint64_t done = 0;
        while (done < h.steps) {
            const std::uint64_t n = std::min<std::uint64_t>(1000, h.steps - done);
            if (sim.step(static_cast<std::size_t>(n)) != RunStatus::ok) {
                out.reason = "the run blew up after " + std::to_string(sim.steps_taken()) + " steps";
                out.steps = sim.steps_taken();
                out.seconds = elapsed();
                return out;
            }
            done += n;
            if (elapsed() > max_seconds) {
                out.reason = "the re-run took longer than " + std::to_string(max_seconds) + " s and was stopped";
                out.steps = done;
                out.seconds = elapsed();
                return out;
            }
        }
        out.steps = done;
        out.computed_hash = hash_hex(sim.hash());
        if (h.analysis.empty()) {
            out.computed = diagnostic_value(sim.diagnostics(), h.quantity);
        } else {
            const LessonReport rep = analyze_lesson(spec, h.analysis, static_cast<double>(h.steps) * spec.integrator.dt);
            const Observable* o = rep.find(h.quantity);
            if (!o) {
                std::string keys;
                for (const auto& ob : rep.observables) keys += (keys.empty() ? "" : ", ") + ob.key;
                out.reason = "analysis \"" + h.analysis + "\" has no observable \"" + h.quantity + "\" (it has " + keys + ")";
                out.seconds = elapsed();
                return out;
            }
            out.computed = o->value;
        }
        out.computed_ok = std::isfinite(out.computed);
        out.seconds = elapsed();
        if (!out.computed_ok) {
            out.reason = "the quantity is not defined for this run (" + std::to_string(out.computed) + ")";
            return out;
        }
        const double tol = handin_tolerance * (out.computed == 0 ? 1.0 : std::abs(out.computed));
        const bool value_ok = std::abs(h.value - out.computed) <= tol;
        const bool hash_ok = !h.hash || *h.hash == out.computed_hash;
        out.verified = value_ok && hash_ok;
        char buf[200];
        if (!hash_ok)
            out.reason = "state hash " + *h.hash + " differs from the re-run's " + out.computed_hash + " (not the same run)";
        else if (!value_ok) {
            std::snprintf(buf, sizeof buf, "value %.6g differs from the re-run's %.6g by %.3g %% (more than 0.5 %%)", h.value,
                          out.computed, 100 * std::abs(h.value - out.computed) / std::max(std::abs(out.computed), 1e-300));
            out.reason = buf;
        } else {
            out.reason = h.hash ? "agrees within 0.5 %, same state hash" : "agrees within 0.5 %";
        }
    } catch (const std::exception& e) {
        out.reason = std::string("the run could not be re-run: ") + e.what();
        out.seconds = elapsed();
    }
    return out;
}

ClassRecords::ClassRecords(double retention_days, std::size_t max_handins, std::size_t max_log, double class_hours)
    : retention_(std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double, std::ratio<86400>>(retention_days))),
      lifetime_(std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double, std::ratio<3600>>(class_hours))),
      max_handins_(max_handins), max_log_(max_log) {}

ClassRecords::Entry* ClassRecords::find_locked(const std::string& code) {
    auto it = classes_.find(code);
    return it == classes_.end() ? nullptr : &it->second;
}

void ClassRecords::purge(std::chrono::system_clock::time_point now) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = classes_.begin(); it != classes_.end();) {
        const bool gone = std::min(it->second.ended.value_or(it->second.expires), it->second.expires) + retention_ <= now;
        if (gone && store_) store_->records_remove(it->first);
        it = gone ? classes_.erase(it) : std::next(it);
    }
}

void ClassRecords::open(const std::string& code, const std::string& token) {
    purge(std::chrono::system_clock::now());
    std::lock_guard<std::mutex> lock(mutex_);
    Entry e;
    e.token_hash = sha256_hex(token);
    e.expires = std::chrono::system_clock::now() + lifetime_;
    if (store_)
        store_->records_open(code, e.token_hash,
                             std::chrono::duration_cast<std::chrono::milliseconds>(e.expires.time_since_epoch()).count());
    classes_[code] = std::move(e);
}

void ClassRecords::close(const std::string& code) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (Entry* e = find_locked(code); e && !e->ended) {
        e->ended = std::chrono::system_clock::now();
        if (store_) store_->records_ended(code, std::chrono::duration_cast<std::chrono::milliseconds>(e->ended->time_since_epoch()).count());
    }
}

void ClassRecords::log(const std::string& code, std::string kind, std::string student, std::string detail) {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry* e = find_locked(code);
    if (!e) return;
    if (e->log.size() >= max_log_) {
        ++e->log_dropped;
        if (store_) store_->records_dropped(code, static_cast<long long>(e->log_dropped));
        return;
    }
    if (detail.size() > 200) {
        std::size_t cut = 200;  // never inside a UTF-8 character
        while (cut > 0 && (static_cast<unsigned char>(detail[cut]) & 0xC0) == 0x80) --cut;
        detail = detail.substr(0, cut) + "...";
    }
    e->log.push_back({now_ms(), std::move(kind), std::move(student), std::move(detail)});
    if (store_) {
        const ActivityRecord& a = e->log.back();
        store_->records_log(code, static_cast<long long>(e->next_seq++), a.time_ms, a.kind, a.student, a.detail);
    }
}

std::optional<std::uint64_t> ClassRecords::add_handin(const std::string& code, const std::string& student,
                                                      const HandinRequest& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry* e = find_locked(code);
    if (!e || e->handins.size() >= max_handins_) return std::nullopt;
    HandinRecord h;
    h.id = e->next_id++;
    h.time_ms = now_ms();
    h.student = student;
    h.request = r;
    h.request.scene_text.clear();  // the scene is not kept: the run is described by its fields
    e->handins.push_back(std::move(h));
    if (store_) store_->records_handin(code, static_cast<long long>(e->handins.back().id), handin_record_json(e->handins.back()).dump());
    return e->handins.back().id;
}

void ClassRecords::set_result(const std::string& code, std::uint64_t id, const HandinResult& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry* e = find_locked(code);
    if (!e) return;
    for (auto& h : e->handins)
        if (h.id == id) {
            h.result = r;
            h.checked = true;
            if (store_) store_->records_handin(code, static_cast<long long>(id), handin_record_json(h).dump());
        }
}

std::size_t ClassRecords::class_count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return classes_.size();
}

std::string csv_text(const std::string& s) {
    std::string v = s;
    if (!v.empty() && (v[0] == '=' || v[0] == '+' || v[0] == '-' || v[0] == '@' || v[0] == '\t')) v = "'" + v;
    if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
    std::string q = "\"";
    for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string csv_number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

ClassRecords::Check ClassRecords::handins_csv(const std::string& code, const std::string& token, std::string& out) {
    purge(std::chrono::system_clock::now());
    std::lock_guard<std::mutex> lock(mutex_);
    Entry* e = find_locked(code);
    if (!e) return Check::unknown;
    if (!constant_time_equal(e->token_hash, sha256_hex(token))) return Check::forbidden;
    out = "id,time_utc,student,answer,quantity,value,computed,verified,reason,steps,dt,integrator,analysis,lesson,hash,computed_hash\n";
    for (const auto& h : e->handins) {
        const auto& q = h.request;
        const auto& r = h.result;
        out += std::to_string(h.id) + "," + iso_time(h.time_ms) + "," + csv_text(h.student) + "," + csv_text(q.answer) + "," +
               csv_text(q.quantity) + "," + csv_number(q.value) + "," + (r.computed_ok ? csv_number(r.computed) : "") + "," +
               (h.checked ? (r.verified ? "yes" : "no") : "pending") + "," + csv_text(h.checked ? r.reason : "") + "," +
               std::to_string(q.steps) + "," + (q.dt ? csv_number(*q.dt) : "") + "," + csv_text(q.integrator.value_or("")) + "," +
               csv_text(q.analysis) + "," + csv_text(q.lesson) + "," + q.hash.value_or("") + "," + r.computed_hash + "\n";
    }
    return Check::ok;
}

ClassRecords::Check ClassRecords::activity_csv(const std::string& code, const std::string& token, std::string& out) {
    purge(std::chrono::system_clock::now());
    std::lock_guard<std::mutex> lock(mutex_);
    Entry* e = find_locked(code);
    if (!e) return Check::unknown;
    if (!constant_time_equal(e->token_hash, sha256_hex(token))) return Check::forbidden;
    out = "time_utc,kind,student,detail\n";
    for (const auto& a : e->log)
        out += iso_time(a.time_ms) + "," + csv_text(a.kind) + "," + csv_text(a.student) + "," + csv_text(a.detail) + "\n";
    if (e->log_dropped)
        out += iso_time(now_ms()) + ",log_full,," + std::to_string(e->log_dropped) + " later events not logged (limit " +
               std::to_string(max_log_) + ")\n";
    return Check::ok;
}

}  // namespace hooke::server
