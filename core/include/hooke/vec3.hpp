#pragma once
/// 3-vector helpers on raw arrays (a double[3], or the three entries of one particle in a 3n
/// state vector such as x + 3 p) and on Vec3 values, in the style of MuJoCo's mju_sub3/mju_dot3
/// and Box2D's b2MulAdd. Each is the textbook expression evaluated left to right (dot is
/// a0 b0 + a1 b1 + a2 b2, cross is (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0)); the build
/// contracts no multiply-add, so code written with them gives the same bits as the same
/// expressions written out by hand.
#include <array>
#include <cmath>

namespace hooke {

using Vec3 = std::array<double, 3>;

// ---- raw arrays; the results are written to r ----

/// a . b
inline double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
/// |a|
inline double norm(const double* a) { return std::sqrt(dot(a, a)); }
/// r = a - b (r may be a or b)
inline void sub(double* r, const double* a, const double* b) {
    r[0] = a[0] - b[0];
    r[1] = a[1] - b[1];
    r[2] = a[2] - b[2];
}
/// r = a + b (r may be a or b)
inline void add(double* r, const double* a, const double* b) {
    r[0] = a[0] + b[0];
    r[1] = a[1] + b[1];
    r[2] = a[2] + b[2];
}
/// r = a s (r may be a)
inline void scale(double* r, const double* a, double s) {
    r[0] = a[0] * s;
    r[1] = a[1] * s;
    r[2] = a[2] * s;
}
/// r = a + s b (r may be a or b)
inline void mul_add(double* r, const double* a, double s, const double* b) {
    r[0] = a[0] + s * b[0];
    r[1] = a[1] + s * b[1];
    r[2] = a[2] + s * b[2];
}
/// r = a x b (r must be neither a nor b)
inline void cross(double* r, const double* a, const double* b) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

// ---- Vec3 values ----

inline double dot(const Vec3& a, const Vec3& b) { return dot(a.data(), b.data()); }
inline double norm(const Vec3& a) { return norm(a.data()); }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline Vec3 mul_add(const Vec3& a, double s, const Vec3& b) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace hooke
