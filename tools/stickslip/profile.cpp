#include "profile.hpp"

#include <cmath>
#include <cstdlib>

#include "stickslip/common/error.hpp"

namespace stickslip::cli {

namespace {
double parse_number(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError(where, "\"" + s + "\" is not a finite number");
  return v;
}
}  // namespace

double SpeedProfile::at(double t) const {
  double v = points.front().second;
  for (const auto& [ti, vi] : points)
    if (t >= ti) v = vi;
  return v;
}

SpeedProfile parse_speed_profile(const std::string& text) {
  const std::string where = "--top-drive-speed";
  SpeedProfile p;
  size_t start = 0;
  int item = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    std::string tok = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                    : comma - start);
    const std::string w = where + " item " + std::to_string(++item);
    size_t colon = tok.find(':');
    double t = 0, v;
    if (colon == std::string::npos) {
      v = parse_number(tok, w);
    } else {
      t = parse_number(tok.substr(0, colon), w + " (time)");
      v = parse_number(tok.substr(colon + 1), w + " (speed)");
    }
    if (!p.points.empty() && t <= p.points.back().first)
      throw InputError(w, "times must increase");
    if (t < 0) throw InputError(w, "time must be >= 0");
    p.points.emplace_back(t, v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (p.points.empty() || p.points.front().first != 0)
    throw InputError(where, "the profile must start at t = 0 (e.g. \"7\" or \"0:5,20:7\")");
  return p;
}

}  // namespace stickslip::cli
