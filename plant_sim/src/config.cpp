#include "stickslip/plant/config.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "stickslip/common/error.hpp"

namespace stickslip::plant {

namespace {

constexpr long kMaxElements = 10000;

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

struct Section {
  std::string name;
  int elements;
  double k, j, c, v;       // per element
  double wall_normal;      // per element [N]
  double radius;           // contact radius [m]
  double impedance;        // Ip*sqrt(G*rho), 0 if lumped
  double length;
};

Section load_section(const ConfigTable& s, double default_el_len, double default_tau) {
  Section out{};
  out.name = s.string_or("name", "section");
  const bool geometric = s.has("od") || s.has("id") || s.has("length");
  const bool lumped = s.has("stiffness") || s.has("inertia") || s.has("elements");
  if (geometric && lumped)
    s.fail("od", "give either geometry (length, od, id, shear_modulus, density) or lumped values "
                 "(elements, stiffness, inertia), not both");
  if (geometric) {
    const double len = s.positive("length");
    const double od = s.positive("od");
    const double id = s.nonnegative_or("id", 0.0);
    if (id >= od) s.fail("id", "inner diameter must be < od (" + std::to_string(od) + " m)");
    const double G = s.positive("shear_modulus");
    const double rho = s.positive("density");
    const double el = s.positive_or("element_length", default_el_len);
    const double count = len / el;
    if (!(count <= kMaxElements))
      s.fail("length", "gives more than " + std::to_string(kMaxElements) + " elements");
    const long n = std::lround(count);
    if (n < 1) s.fail("length", "shorter than half an element; no elements");
    const double L = len / static_cast<double>(n);
    const double ip = std::numbers::pi / 32.0 * (std::pow(od, 4) - std::pow(id, 4));
    out.elements = static_cast<int>(n);
    out.k = G * ip / L;
    out.j = rho * ip * L;
    out.impedance = ip * std::sqrt(G * rho);
    out.radius = od / 2;
    out.length = len;
  } else {
    out.elements = static_cast<int>(s.integer_in("elements", 1, kMaxElements));
    out.k = s.positive("stiffness");
    out.j = s.positive("inertia");
    out.radius = s.nonnegative_or("contact_radius", 0.0);
    out.impedance = 0;
    out.length = s.positive_or("element_length", default_el_len) * out.elements;
  }
  if (s.has("damping") && s.has("damping_time_constant"))
    s.fail("damping", "give damping or damping_time_constant, not both");
  if (s.has("damping"))
    out.c = s.nonnegative_or("damping", 0.0);
  else
    out.c = s.nonnegative_or("damping_time_constant", default_tau) * out.k;
  // Derived values can overflow or underflow even when every input is finite.
  const std::string what = s.has("od") ? "od" : "stiffness";
  if (!(std::isfinite(out.k) && out.k > 0))
    s.fail(what, "gives a stiffness per element that is not finite and > 0 (" + fmt(out.k) + ")");
  if (!(std::isfinite(out.j) && out.j > 0))
    s.fail(what, "gives an inertia per element that is not finite and > 0 (" + fmt(out.j) + ")");
  if (!std::isfinite(out.c)) s.fail("damping_time_constant", "gives a non-finite damping");
  out.v = s.nonnegative_or("viscous_friction", 0.0);
  out.wall_normal = s.nonnegative_or("wall_normal_force", 0.0);
  if (out.wall_normal > 0 && !(out.radius > 0))
    s.fail("contact_radius", "needed (> 0) where wall_normal_force is set on a lumped section");
  s.reject_unknown();
  return out;
}

FrictionLaw load_friction(const ConfigTable& t, bool needs_normal) {
  FrictionLaw f;
  f.mu = t.nonnegative_or("mu", 0.0);
  f.normal = needs_normal ? t.nonnegative_or("weight_on_bit", 0.0) : 1.0;
  f.radius = needs_normal ? t.nonnegative_or("radius", 0.0) : 1.0;
  f.omega0 = t.positive_or("omega0", 1.0);
  f.p = t.nonnegative_or("p", 0.0);
  f.D = t.number_or("D", 0.0);
  f.omega1 = t.positive_or_inf("omega1", INFINITY);
  // The law must be finite and odd around 0; check a sweep so nothing non-finite can run.
  for (double w = -50; w <= 50; w += 0.25) {
    if (!std::isfinite(f.torque(w)) || !std::isfinite(f.slope(w)))
      t.fail("omega0", "the friction law is not finite at w = " + std::to_string(w));
  }
  return f;
}

}  // namespace

Model load_model(const ConfigTable& root) {
  Model m;
  m.name = root.string_or("name", "unnamed");
  const ConfigTable st = root.required_table("string");
  m.element_length = st.positive_or("element_length", 28.0);
  const double tau = st.nonnegative_or("damping_time_constant", 0.0);
  auto secs = st.tables("section");
  if (secs.empty()) st.fail("section", "no sections: at least one [[string.section]] is required");
  std::vector<Section> sections;
  long total = 0;
  for (const auto& s : secs) {
    sections.push_back(load_section(s, m.element_length, tau));
    total += sections.back().elements;
    if (total > kMaxElements)
      st.fail("section", "more than " + std::to_string(kMaxElements) + " elements in all");
  }
  st.reject_unknown();

  const ConfigTable bit = root.required_table("bit");
  m.nominal.bit = load_friction(bit, true);
  bit.reject_unknown();

  bool any_wall = false;
  for (const auto& s : sections) any_wall |= s.wall_normal > 0;
  if (auto wall = root.table("wall")) {
    m.nominal.wall = load_friction(*wall, false);
    wall->reject_unknown();
  } else if (any_wall) {
    root.fail("wall", "missing: sections set wall_normal_force, so the [wall] law is required");
  }

  for (size_t si = 0; si < sections.size(); ++si) {
    const auto& s = sections[si];
    m.section_names.push_back(s.name);
    m.string_length += s.length;
    if (m.impedance == 0 && s.impedance > 0) m.impedance = s.impedance;  // the top (pipe) section
    for (int e = 0; e < s.elements; ++e) {
      m.k.push_back(s.k);
      m.j.push_back(s.j);
      m.c.push_back(s.c);
      m.v.push_back(s.v);
      m.section.push_back(static_cast<int>(si));
      if (any_wall) {
        m.nominal.wall_normal.push_back(s.wall_normal);
        m.nominal.wall_radius.push_back(s.radius);
      }
    }
  }

  const ConfigTable td = root.required_table("top_drive");
  const std::string kind = td.choice("model", {"ideal", "pi"}, "ideal");
  m.drive.kind = kind == "pi" ? DriveKind::PI : DriveKind::Ideal;
  m.drive.slew_limit = td.positive_or("slew_limit", 10.0);
  m.drive.inertia = td.positive_or("inertia", 2900.0);
  m.drive.torque_limit = td.positive_or("torque_limit", 60000.0);
  // Default stiff PI: closed-loop speed bandwidth ~10 rad/s on the drive inertia.
  m.drive.kp = td.positive_or("kp", 10.0 * m.drive.inertia);
  m.drive.ki = td.positive_or("ki", 2.0 * m.drive.kp);
  if (!std::isfinite(m.drive.kp) || !std::isfinite(m.drive.ki))
    td.fail(td.has("kp") ? "kp" : "inertia", "gives non-finite PI gains (kp = " +
                                                 fmt(m.drive.kp) + ", ki = " + fmt(m.drive.ki) + ")");
  // Lumped sections carry no geometry: sqrt(k j) = Ip sqrt(G rho) = Z of the top element.
  if (m.impedance == 0) m.impedance = std::sqrt(m.k[0] * m.j[0]);
  td.reject_unknown();
  return m;
}

SimOptions load_sim_options(const ConfigTable& root) {
  SimOptions o;
  if (auto s = root.table("simulation")) {
    o.rtol = s->number_in_or("rtol", 1e-12, 1e-2, o.rtol);
    o.atol_speed = s->number_in_or("atol_speed", 1e-14, 1.0, o.atol_speed);
    o.atol_twist = s->number_in_or("atol_twist", 1e-16, 1.0, o.atol_twist);
    o.output_step = s->number_in_or("output_step", 1e-4, 1.0, o.output_step);
    o.max_steps = s->integer_in_or("max_steps", 10, 10000000, o.max_steps);
    s->reject_unknown();
  }
  return o;
}

std::string canonical_model_text(const Model& m) {
  std::ostringstream o;
  o.precision(17);
  auto law = [&](const FrictionLaw& f) {
    o << f.mu << ' ' << f.normal << ' ' << f.radius << ' ' << f.omega0 << ' ' << f.p << ' ' << f.D
      << ' ' << f.omega1 << '\n';
  };
  o << "elements " << m.elements() << '\n';
  for (int i = 0; i < m.elements(); ++i)
    o << m.k[i] << ' ' << m.j[i] << ' ' << m.c[i] << ' ' << m.v[i] << '\n';
  law(m.nominal.bit);
  law(m.nominal.wall);
  for (size_t i = 0; i < m.nominal.wall_normal.size(); ++i)
    o << m.nominal.wall_normal[i] << ' ' << m.nominal.wall_radius[i] << '\n';
  o << "drive " << static_cast<int>(m.drive.kind) << ' ' << m.drive.slew_limit << ' '
    << m.drive.inertia << ' ' << m.drive.torque_limit << ' ' << m.drive.kp << ' ' << m.drive.ki
    << '\n';
  return o.str();
}

}  // namespace stickslip::plant
