#include "scenes/json_reader.hpp"

#include <cstdio>

namespace hooke::detail {

std::string fmt_num(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return buf;
}

std::string pointer_escape(const std::string& key) {
    std::string out;
    for (char ch : key) {
        if (ch == '~') out += "~0";
        else if (ch == '/') out += "~1";
        else out += ch;
    }
    return out;
}

void JsonReader::only(const nlohmann::json& obj, const std::string& ptr,
                      std::initializer_list<const char*> allowed) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool ok = false;
        for (const char* a : allowed) ok = ok || it.key() == a;
        if (!ok) {
            std::string list;
            for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
            fail(ptr + "/" + pointer_escape(it.key()), "unknown field (expected one of: " + list + ")");
        }
    }
}

static const char* type_name(const nlohmann::json& j) { return j.type_name(); }

bool JsonReader::number(const nlohmann::json& obj, const std::string& ptr, const char* key, double& out) {
    auto it = obj.find(key);
    if (it == obj.end()) return false;
    const std::string p = ptr + "/" + key;
    if (!it->is_number()) {
        fail(p, std::string("must be a number, got ") + type_name(*it));
        return false;
    }
    const double x = it->get<double>();
    if (!std::isfinite(x)) {
        fail(p, "must be a finite number, got " + fmt_num(x));
        return false;
    }
    out = x;
    return true;
}

bool JsonReader::boolean(const nlohmann::json& obj, const std::string& ptr, const char* key, bool& out) {
    auto it = obj.find(key);
    if (it == obj.end()) return false;
    if (!it->is_boolean()) {
        fail(ptr + "/" + key, std::string("must be true or false, got ") + type_name(*it));
        return false;
    }
    out = it->get<bool>();
    return true;
}

bool JsonReader::string(const nlohmann::json& obj, const std::string& ptr, const char* key, std::string& out) {
    auto it = obj.find(key);
    if (it == obj.end()) return false;
    if (!it->is_string()) {
        fail(ptr + "/" + key, std::string("must be a string, got ") + type_name(*it));
        return false;
    }
    out = it->get<std::string>();
    return true;
}

bool JsonReader::vec3(const nlohmann::json& obj, const std::string& ptr, const char* key, Vec3& out) {
    auto it = obj.find(key);
    if (it == obj.end()) return false;
    const std::string p = ptr + "/" + key;
    if (!it->is_array() || it->size() != 3) {
        fail(p, "must be an array of 3 numbers");
        return false;
    }
    Vec3 r{};
    bool ok = true;
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& e = (*it)[i];
        if (!e.is_number()) {
            fail(p + "/" + std::to_string(i), std::string("must be a number, got ") + type_name(e));
            ok = false;
            continue;
        }
        r[i] = e.get<double>();
        if (!std::isfinite(r[i])) {
            fail(p + "/" + std::to_string(i), "must be a finite number, got " + fmt_num(r[i]));
            ok = false;
        }
    }
    if (ok) out = r;
    return ok;
}

void JsonReader::positive(const std::string& pointer, double x) {
    if (!(x > 0)) fail(pointer, "must be > 0, got " + fmt_num(x));
}

void JsonReader::non_negative(const std::string& pointer, double x) {
    if (!(x >= 0)) fail(pointer, "must be >= 0, got " + fmt_num(x));
}

}  // namespace hooke::detail
