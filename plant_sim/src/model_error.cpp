#include "stickslip/plant/model_error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "stickslip/common/error.hpp"

namespace stickslip::plant {

namespace {

// A string s times as long with as many elements: each element s times as long.
void scale_length(Model& m, double s) {
  for (int i = 0; i < m.elements(); ++i) {
    const auto e = static_cast<std::size_t>(i);
    m.k[e] /= s;
    m.c[e] /= s;
    m.j[e] *= s;
    m.v[e] *= s;
  }
  for (double& n : m.nominal.wall_normal) n *= s;
  m.element_length *= s;
  m.string_length *= s;
}

struct Key {
  const char* name;
  double ModelError::*field;
  double lo, hi, none;
};

const Key kKeys[] = {
    {"length", &ModelError::length, 0.2, 5, 1},
    {"stiffness", &ModelError::stiffness, 0.2, 5, 1},
    {"wall_mu", &ModelError::wall_friction, 0.2, 5, 1},
    {"bit_mu", &ModelError::bit_friction, 0.2, 5, 1},
    {"bit_p", &ModelError::bit_p, 0.1, 10, -1},
    {"wob", &ModelError::wob, 0.2, 5, 1},
    {"sensor_bias", &ModelError::sensor_bias, -0.5, 0.5, 0},
    {"sensor_gain", &ModelError::sensor_scale, 0.5, 2, 1},
    {"drive_gain", &ModelError::drive_gain, 0.2, 5, 1},
    {"drive_inertia", &ModelError::drive_inertia, 0.2, 5, 1},
};

std::string key_list() {
  std::string s;
  for (const Key& k : kKeys) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

}  // namespace

bool ModelError::none() const { return format_model_error(*this).empty(); }

Model apply_model_error(const Model& base, const ModelError& e) {
  Model m = base;
  if (e.length != 1) scale_length(m, e.length);
  for (double& k : m.k) k *= e.stiffness;
  for (double& n : m.nominal.wall_normal) n *= e.wall_friction;
  m.nominal.bit.mu *= e.bit_friction;
  if (e.bit_p >= 0) m.nominal.bit.p = e.bit_p;
  m.nominal.bit.normal *= e.wob;
  m.drive.kp *= e.drive_gain;
  m.drive.ki *= e.drive_gain;
  m.drive.inertia *= e.drive_inertia;
  return m;
}

ModelError parse_model_error(const std::string& text, const std::string& where) {
  ModelError e;
  std::set<std::string> seen;
  if (!text.empty() && (text.front() == ',' || text.back() == ','))
    throw InputError(where, "an empty item in '" + text + "' (KEY=VALUE,KEY=VALUE)");
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(std::remove(item.begin(), item.end(), ' '), item.end());
    if (item.empty()) throw InputError(where, "an empty item in '" + text + "' (KEY=VALUE,KEY=VALUE)");
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(where, "'" + item + "' is not KEY=VALUE (keys: " + key_list() + ")");
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    const Key* key = nullptr;
    for (const Key& k : kKeys)
      if (name == k.name) key = &k;
    if (!key) throw InputError(where, "unknown key '" + name + "' (keys: " + key_list() + ")");
    if (!seen.insert(name).second) throw InputError(where, "'" + name + "' given twice");
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError(where, name + " = '" + value + "' is not a number");
    if (v < key->lo || v > key->hi) {
      char why[160];
      std::snprintf(why, sizeof why, "%s = %g is outside %g to %g", key->name, v, key->lo, key->hi);
      throw InputError(where, why);
    }
    e.*(key->field) = v;
  }
  return e;
}

std::string format_model_error(const ModelError& e) {
  std::string s;
  for (const Key& k : kKeys) {
    if (e.*(k.field) == k.none) continue;
    char v[48];
    std::snprintf(v, sizeof v, "%s=%.12g", k.name, e.*(k.field));
    s += (s.empty() ? "" : ",") + std::string(v);
  }
  return s;
}

}  // namespace stickslip::plant
