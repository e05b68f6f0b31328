#pragma once
// A well's trajectory from its survey: stations of measured depth, inclination and azimuth,
// joined by minimum curvature (each course between two stations is a circular arc).
// Directions are unit vectors in (north, east, down).
#include <array>
#include <vector>

namespace stickslip::plant {

using Vec3 = std::array<double, 3>;

struct SurveyStation {
  double md = 0;   // measured depth [m]
  double inc = 0;  // inclination from vertical [rad]
  double azi = 0;  // azimuth from north [rad]
};

// Stations with strictly increasing md, the first at md 0 (checked by the config loader).
struct Survey {
  std::vector<SurveyStation> stations;
  double last_md() const { return stations.empty() ? 0.0 : stations.back().md; }
};

Vec3 direction(double inc, double azi);

// Tangent at `md` on the minimum-curvature path (the arc's own direction: slerp between the
// course's end directions). md must lie in [0, last_md].
Vec3 tangent_at(const Survey& s, double md);

// True vertical depth at `md` (minimum curvature, ratio factor on the partial course).
double tvd_at(const Survey& s, double md);

// Dogleg angle between two directions [rad].
double dogleg(const Vec3& a, const Vec3& b);

}  // namespace stickslip::plant
