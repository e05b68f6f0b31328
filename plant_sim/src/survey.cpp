#include "stickslip/plant/survey.hpp"

#include <algorithm>
#include <cmath>

namespace stickslip::plant {

namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Index of the course (stations i, i+1) holding md.
size_t course_of(const Survey& s, double md) {
  const auto& st = s.stations;
  const auto it = std::upper_bound(st.begin(), st.end(), md,
                                   [](double v, const SurveyStation& x) { return v < x.md; });
  const size_t i = it == st.begin() ? 0 : static_cast<size_t>(it - st.begin()) - 1;
  return std::min(i, st.size() >= 2 ? st.size() - 2 : 0);
}

// Point on the arc from a to b (dogleg beta) at fraction f; the arc's tangent there.
Vec3 slerp(const Vec3& a, const Vec3& b, double beta, double f) {
  if (beta < 1e-12) {
    Vec3 t{a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
    const double n = std::sqrt(dot(t, t));
    return {t[0] / n, t[1] / n, t[2] / n};
  }
  const double sa = std::sin((1 - f) * beta) / std::sin(beta), sb = std::sin(f * beta) / std::sin(beta);
  return {sa * a[0] + sb * b[0], sa * a[1] + sb * b[1], sa * a[2] + sb * b[2]};
}

// Vertical rise of an arc of length len from a to b (dogleg beta): len/2 (a_z + b_z) RF.
double arc_tvd(const Vec3& a, const Vec3& b, double beta, double len) {
  const double rf = beta < 1e-9 ? 1.0 : 2.0 / beta * std::tan(beta / 2);
  return len / 2 * (a[2] + b[2]) * rf;
}

}  // namespace

Vec3 direction(double inc, double azi) {
  return {std::sin(inc) * std::cos(azi), std::sin(inc) * std::sin(azi), std::cos(inc)};
}

double dogleg(const Vec3& a, const Vec3& b) {
  // atan2 of |a x b| and a.b: accurate for small angles, where acos is not.
  const Vec3 c{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  return std::atan2(std::sqrt(dot(c, c)), dot(a, b));
}

Vec3 tangent_at(const Survey& s, double md) {
  const auto& st = s.stations;
  if (st.size() == 1) return direction(st[0].inc, st[0].azi);
  const size_t i = course_of(s, md);
  const Vec3 a = direction(st[i].inc, st[i].azi), b = direction(st[i + 1].inc, st[i + 1].azi);
  const double f = (md - st[i].md) / (st[i + 1].md - st[i].md);
  return slerp(a, b, dogleg(a, b), std::clamp(f, 0.0, 1.0));
}

double tvd_at(const Survey& s, double md) {
  const auto& st = s.stations;
  if (st.size() == 1) return md * std::cos(st[0].inc);
  double tvd = 0;
  for (size_t i = 0; i + 1 < st.size() && st[i].md < md; ++i) {
    const Vec3 a = direction(st[i].inc, st[i].azi), b = direction(st[i + 1].inc, st[i + 1].azi);
    const double beta = dogleg(a, b), len = st[i + 1].md - st[i].md;
    const double f = std::min(1.0, (md - st[i].md) / len);
    // The part of the course down to md is itself an arc from a to its point at f.
    tvd += arc_tvd(a, slerp(a, b, beta, f), beta * f, len * f);
  }
  return tvd;
}

}  // namespace stickslip::plant
