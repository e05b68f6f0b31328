#include "stickslip/plant/depth.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "stickslip/common/error.hpp"

namespace stickslip::plant {

namespace {
std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
}  // namespace

VerticalWell::VerticalWell(Model base) : base_(std::move(base)) {
  for (int s : base_.section) top_elements_ += s == 0 ? 1 : 0;
  // The model keeps no per-section length: the top section's elements are of the string's
  // nominal element length (exact for lumped presets; geometric sections round their length
  // to whole elements of about that length).
  top_element_length_ = base_.element_length;
}

Model VerticalWell::at(double bit_depth) const {
  const double below = base_.string_length - top_elements_ * top_element_length_;  // BHA etc.
  const long n = std::lround((bit_depth - below) / top_element_length_);
  if (!std::isfinite(bit_depth) || n < 1)
    throw InputError("bit_depth", fmt(bit_depth) + " m: the string below the top section is " +
                                      fmt(below) + " m long; the top section ('" +
                                      base_.section_names.at(0) + "') needs at least one element");
  if (n > 10000) throw InputError("bit_depth", fmt(bit_depth) + " m gives more than 10000 elements");
  Model m = base_;
  const int add = static_cast<int>(n) - top_elements_;
  if (add < 0) {  // cut at the top: drop the first -add elements
    auto cut = [&](auto& v) { v.erase(v.begin(), v.begin() - add); };
    cut(m.k), cut(m.j), cut(m.c), cut(m.v), cut(m.section);
    if (!m.nominal.wall_normal.empty()) cut(m.nominal.wall_normal), cut(m.nominal.wall_radius);
  } else if (add > 0) {  // extend at the top with copies of the top element
    auto grow = [&](auto& v) { v.insert(v.begin(), static_cast<size_t>(add), v.front()); };
    grow(m.k), grow(m.j), grow(m.c), grow(m.v), grow(m.section);
    if (!m.nominal.wall_normal.empty()) grow(m.nominal.wall_normal), grow(m.nominal.wall_radius);
  }
  m.string_length = below + static_cast<double>(n) * top_element_length_;
  return m;
}

std::vector<double> state_at_depth(const Model& from, const double* x, const Model& to) {
  const Layout lo = Layout::of(from), ln = Layout::of(to);
  std::vector<double> out(static_cast<size_t>(ln.size()), 0.0);
  for (int s = 0; s < ln.off && s < lo.off; ++s) out[static_cast<size_t>(s)] = x[s];
  const int add = ln.n - lo.n;
  for (int i = 0; i < ln.n; ++i) {
    const int src = i < add ? 0 : i - add;
    out[static_cast<size_t>(ln.w(i))] = x[lo.w(src)];
    out[static_cast<size_t>(ln.phi(i))] = x[lo.phi(src)];
  }
  return out;
}

std::unique_ptr<WellAtDepth> well_at_depth(const Model& base) {
  return std::make_unique<VerticalWell>(base);
}

std::unique_ptr<WellAtDepth> well_at_depth(const WellConfig& w) {
  if (!w.sections.empty() && w.sections.front().geometric) return std::make_unique<SurveyWell>(w);
  return std::make_unique<VerticalWell>(build_model(w));
}

}  // namespace stickslip::plant
