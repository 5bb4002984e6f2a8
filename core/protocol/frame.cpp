// Binary state frames (docs/protocol.md "Frames"): 56-byte little-endian header, float64
// diagnostics, float32 positions in model order, optional float32 spring strains.
#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "hooke/controller.hpp"

namespace hooke {

static_assert(std::endian::native == std::endian::little,
              "frames are little-endian; a big-endian port must byte-swap here");

namespace frame_format {
namespace {
/// The diagnostics of a frame, in frame order: name and unit (docs/protocol.md "Diagnostics order").
struct Channel {
    const char* name;
    const char* unit;
};
constexpr Channel channels[] = {
    {"t", "s"}, {"kinetic", "J"}, {"spring", "J"}, {"gravity", "J"}, {"contact", "J"}, {"dissipated", "J"},
    {"total", "J"}, {"px", "kg m/s"}, {"py", "kg m/s"}, {"pz", "kg m/s"}, {"Lx", "kg m^2/s"},
    {"Ly", "kg m^2/s"}, {"Lz", "kg m^2/s"}, {"comx", "m"}, {"comy", "m"}, {"comz", "m"}, {"max_strain", "-"},
    {"energy_reference", "J"}, {"drift", "J"}, {"dt", "s"}, {"h_omega", "-"}, {"limit", "-"}, {"steps", "-"},
    {"force_evals", "-"}, {"Ixx", "kg m^2"}, {"Ixy", "kg m^2"}, {"Ixz", "kg m^2"}, {"Iyx", "kg m^2"},
    {"Iyy", "kg m^2"}, {"Iyz", "kg m^2"}, {"Izx", "kg m^2"}, {"Izy", "kg m^2"}, {"Izz", "kg m^2"},
    {"vibration", "J"}, {"tilt", "rad"}, {"precession", "rad"}, {"ratio", "-"}, {"level", "-"},
    {"drag", "J"}, {"work", "J"}, {"period", "s"}, {"nutation_period", "s"}, {"precession_rate", "rad/s"},
    {"history_t0", "s"}, {"history_t1", "s"}, {"spin", "rad/s"}, {"strobe_t", "s"}, {"strobe_period", "s"}};
template <std::size_t Field>
std::vector<std::string> column() {
    std::vector<std::string> out;
    for (const Channel& c : channels) out.emplace_back(Field == 0 ? c.name : c.unit);
    return out;
}
}  // namespace

const std::vector<std::string>& diagnostic_names() {
    static const std::vector<std::string> names = column<0>();
    return names;
}

const std::vector<std::string>& diagnostic_units() {
    static const std::vector<std::string> units = column<1>();
    return units;
}

std::size_t diagnostic_index(std::string_view name) {
    for (std::size_t i = 0; i < std::size(channels); ++i)
        if (name == channels[i].name) return i;
    throw std::out_of_range("no frame diagnostic named " + std::string(name));
}
}  // namespace frame_format

namespace {
template <class T>
void put(std::uint8_t* base, std::size_t offset, T value) {
    std::memcpy(base + offset, &value, sizeof(T));
}
template <class T>
T get(const std::uint8_t* base, std::size_t offset) {
    T value;
    std::memcpy(&value, base + offset, sizeof(T));
    return value;
}
}  // namespace

/// The top's spin about its figure axis e3 (pivot role -> axis role): omega3 = (L . e3) / I3 with
/// I3 = e3 . I_com . e3 (the axial moment is the same about every point of the axis, so L about
/// the pivot or about the centre of mass gives the same omega3 for a body symmetric about e3).
/// NaN when the scene is not a top.
double top_spin(const Model& m, const State& s, const Diagnostics& g) {
    if (m.role_pivot < 0 || m.role_axis < 0) return std::numeric_limits<double>::quiet_NaN();
    const double* a = s.x.data() + 3 * static_cast<std::size_t>(m.role_pivot);
    const double* b = s.x.data() + 3 * static_cast<std::size_t>(m.role_axis);
    double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double len = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (!(len > 0)) return std::numeric_limits<double>::quiet_NaN();
    for (double& c : e) c /= len;
    double i3 = 0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) i3 += e[r] * g.inertia[3 * r + c] * e[c];
    const double l3 = g.angular_momentum[0] * e[0] + g.angular_momentum[1] * e[1] + g.angular_momentum[2] * e[2];
    return i3 > 0 ? l3 / i3 : std::numeric_limits<double>::quiet_NaN();
}

void Controller::encode_frame(std::vector<std::uint8_t>& out, double send_ms, bool strains) {
    using namespace frame_format;
    const std::size_t d = diagnostic_names().size();
    const std::size_t n = sim_ ? sim_->model().n : 0;
    const std::size_t s = sim_ ? sim_->model().n_springs() : 0;
    if (!sim_) strains = false;
    const std::size_t w = sim_ ? watch_.size() : 0;
    const std::size_t bytes = header_bytes + 8 * d + 12 * n + (strains ? 4 * s : 0) + (w > 0 ? 8 + 8 * w : 0);
    out.resize(bytes);
    std::uint8_t* p = out.data();
    std::uint16_t flags = (strains ? flag_strains : 0) | (behind_ ? flag_behind : 0) | (w > 0 ? flag_watch : 0);
    put<std::uint32_t>(p, 0, magic);
    put<std::uint16_t>(p, 4, version);
    put<std::uint16_t>(p, 6, flags);
    put<std::uint32_t>(p, 8, sequence_++);
    put<std::uint32_t>(p, 12, static_cast<std::uint32_t>(status_));
    put<double>(p, 16, sim_ ? sim_->state().t : 0.0);
    put<double>(p, 24, send_ms);
    put<std::uint32_t>(p, 32, static_cast<std::uint32_t>(n));
    put<std::uint32_t>(p, 36, static_cast<std::uint32_t>(s));
    put<std::uint32_t>(p, 40, static_cast<std::uint32_t>(d));
    put<std::uint32_t>(p, 44, sim_ ? static_cast<std::uint32_t>(sim_->revision()) : 0u);
    put<std::uint64_t>(p, 48, sim_ ? sim_->hash() : 0u);

    std::vector<double> diag(d, 0.0);
    if (sim_) {
        const Diagnostics g = sim_->diagnostics();
        const double dt = sim_->dt();
        const double values[] = {g.t, g.kinetic, g.spring, g.gravity, g.contact, g.dissipated, g.total,
                                 g.momentum[0], g.momentum[1], g.momentum[2],
                                 g.angular_momentum[0], g.angular_momentum[1], g.angular_momentum[2],
                                 g.com[0], g.com[1], g.com[2], g.max_strain,
                                 sim_->energy_reference(), g.total - sim_->energy_reference(), dt,
                                 dt * omega_max_, h_omega_limit_,
                                 static_cast<double>(sim_->steps_taken()),
                                 static_cast<double>(sim_->force_evals())};
        std::size_t i = 0;
        for (double v : values) diag[i++] = v;
        for (double v : g.inertia) diag[i++] = v;
        diag[i++] = g.vibration;
        const auto top = top_trace_.sample(sim_->model(), sim_->state());
        diag[i++] = top[0];
        diag[i++] = top[1];
        const double ratio = stability_ratio(dt * omega_max_, h_omega_limit_);
        diag[i++] = ratio;
        diag[i++] = static_cast<double>(stability_level(ratio));
        diag[i++] = g.drag;
        diag[i++] = sim_->user_work();
        const ReadoutValues r = readout_values();
        diag[i++] = r.period;
        diag[i++] = r.nutation_period;
        diag[i++] = r.precession_rate;
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        diag[i++] = history_.empty() ? nan : history_.front().state.t;
        diag[i++] = history_.empty() ? nan : history_.back().state.t;
        diag[i++] = top_spin(sim_->model(), sim_->state(), g);
        strobe_sync();
        const bool strobed = strobe_on_ && strobe_x_.size() == sim_->state().x.size();
        diag[i++] = strobed ? strobe_t_ : nan;
        diag[i++] = strobed ? strobe_period_ : nan;
    } else {
        diag[diagnostic_index("limit")] = std::numeric_limits<double>::infinity();
        diag[diagnostic_index("tilt")] = diag[diagnostic_index("precession")] = std::numeric_limits<double>::quiet_NaN();  // no top
        for (const char* name : {"period", "nutation_period", "precession_rate", "history_t0", "history_t1", "spin", "strobe_t", "strobe_period"})
            diag[diagnostic_index(name)] = std::numeric_limits<double>::quiet_NaN();
    }
    std::memcpy(p + header_bytes, diag.data(), 8 * d);

    std::size_t off = header_bytes + 8 * d;
    if (sim_) {
        // with the stroboscope on: the body as it was at the last flash
        const std::vector<double>& x = strobe_on_ && strobe_x_.size() == sim_->state().x.size() ? strobe_x_ : sim_->state().x;
        for (std::size_t i = 0; i < 3 * n; ++i, off += 4) put<float>(p, off, static_cast<float>(x[i]));
        if (strains) {
            const Model& m = sim_->model();
            for (std::size_t k = 0; k < s; ++k, off += 4) {
                put<float>(p, off, static_cast<float>(spring_strain(m, x.data(), k)));
            }
        }
    }
    if (w > 0) {
        // The watched series: u32 count, u32 0, then f64 values (read them with a DataView: the
        // offset is a multiple of 4 only).
        std::vector<double> values;
        watch_values(values);
        put<std::uint32_t>(p, off, static_cast<std::uint32_t>(w));
        put<std::uint32_t>(p, off + 4, 0u);
        off += 8;
        for (double v : values) {
            put<double>(p, off, v);
            off += 8;
        }
    }
}

std::vector<std::uint8_t> Controller::frame(double send_ms, bool strains) {
    std::vector<std::uint8_t> out;
    encode_frame(out, send_ms, strains);
    return out;
}

std::optional<FrameView> decode_frame(const std::uint8_t* p, std::size_t size) {
    using namespace frame_format;
    if (p == nullptr || size < header_bytes || get<std::uint32_t>(p, 0) != magic) return std::nullopt;
    FrameView f;
    f.version = get<std::uint16_t>(p, 4);
    f.flags = get<std::uint16_t>(p, 6);
    f.sequence = get<std::uint32_t>(p, 8);
    f.status = get<std::uint32_t>(p, 12);
    f.t = get<double>(p, 16);
    f.send_ms = get<double>(p, 24);
    f.n = get<std::uint32_t>(p, 32);
    f.springs = get<std::uint32_t>(p, 36);
    const std::uint64_t d = get<std::uint32_t>(p, 40);
    f.revision = get<std::uint32_t>(p, 44);
    f.hash = get<std::uint64_t>(p, 48);
    if (f.version != version) return std::nullopt;
    const std::uint64_t body = header_bytes + 8 * d + 12 * std::uint64_t{f.n} +
                               ((f.flags & flag_strains) ? 4 * std::uint64_t{f.springs} : 0);
    std::uint64_t need = body, w = 0;
    if (f.flags & flag_watch) {
        if (body + 8 > size) return std::nullopt;
        w = get<std::uint32_t>(p, static_cast<std::size_t>(body));
        need = body + 8 + 8 * w;
    }
    if (need != size) return std::nullopt;
    f.diagnostics.resize(d);
    if (d > 0) std::memcpy(f.diagnostics.data(), p + header_bytes, 8 * d);
    f.positions.resize(3 * std::size_t{f.n});
    if (f.n > 0) std::memcpy(f.positions.data(), p + header_bytes + 8 * d, 12 * std::size_t{f.n});
    if ((f.flags & flag_strains) && f.springs > 0) {
        f.strains.resize(f.springs);
        std::memcpy(f.strains.data(), p + header_bytes + 8 * d + 12 * std::size_t{f.n}, 4 * std::size_t{f.springs});
    }
    if (w > 0) {
        f.watch.resize(static_cast<std::size_t>(w));
        std::memcpy(f.watch.data(), p + body + 8, 8 * static_cast<std::size_t>(w));
    }
    return f;
}

}  // namespace hooke
