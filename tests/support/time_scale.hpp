#pragma once
// How long the server tests wait for an answer before they call it missing. The defaults suit a Release
// build; a sanitizer build runs the server several times slower, so CI's sanitizer pass sets
// HOOKE_TEST_TIME_SCALE (a factor, e.g. 4) and every default wait grows by it. Waits that a test asserts
// as a requirement ("within 5 s") pass their own timeout and are not scaled.
#include <cstdlib>

namespace hooke::test {

inline double time_scale() {
    static const double s = [] {
        const char* v = std::getenv("HOOKE_TEST_TIME_SCALE");
        const double x = v ? std::atof(v) : 1.0;
        return x >= 1.0 ? x : 1.0;
    }();
    return s;
}

/// The default wait for a message or an HTTP answer: 5 s times the scale.
inline double default_wait_s() { return 5.0 * time_scale(); }

/// A test's own wait for a step of its set-up (a big scene's `loaded`, a grace period it then
/// waits out), which is no requirement of the server: `s` [s] times the scale.
inline double scaled_s(double s) { return s * time_scale(); }

}  // namespace hooke::test
