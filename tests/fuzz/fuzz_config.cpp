// Fuzz target: the config parser (ConfigDoc::parse over toml++) and the plant config loaders
// (plant::load_model, plant::load_sim_options).
//
// Input: the text of a config file.
// Invariants:
//  - the only exception ever thrown is stickslip::InputError, with a non-empty location and
//    message (a std::bad_alloc, std::out_of_range, ... or a crash is a bug);
//  - a model that loads is physical and finite: 1..10000 elements, per-element vectors of one
//    size, k and j finite and > 0, c and v finite and >= 0, a finite positive element length,
//    string length and impedance, a finite positive drive (slew, inertia, torque limit, kp, ki),
//    finite friction parameters whose torque and slope are finite over the whole speed range of
//    the bus (|w| <= 60 rad/s), wall vectors either empty or one per element, finite, and a
//    contact radius wherever there is a wall force;
//  - loading is deterministic (the same text loads to the same canonical model text);
//  - simulation options that load are inside their documented ranges.
#include <cmath>
#include <cstdlib>
#include <exception>
#include <typeinfo>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "stickslip/common/config_reader.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/plant/config.hpp"

using namespace stickslip;

namespace {

bool pos(double v) { return std::isfinite(v) && v > 0; }
bool nonneg(double v) { return std::isfinite(v) && v >= 0; }

void check_law(const plant::FrictionLaw& f, const char* which) {
  FUZZ_CHECK(nonneg(f.mu) && nonneg(f.normal) && nonneg(f.radius) && pos(f.omega0) &&
                 nonneg(f.p) && std::isfinite(f.D) && !std::isnan(f.omega1) && f.omega1 > 0,
             "%s law: mu %g N %g r %g omega0 %g p %g D %g omega1 %g", which, f.mu, f.normal,
             f.radius, f.omega0, f.p, f.D, f.omega1);
  // The sweep the loader uses, and points off its 0.25 rad/s grid, to the bus range.
  for (double w : {-60.0, -50.0, -1.0, -1e-3, -1e-9, 0.0, 1e-9, 1e-3, 0.1, 0.55, 1.0, 3.3, 17.0,
                   50.0, 60.0}) {
    FUZZ_CHECK(std::isfinite(f.torque(w)) && std::isfinite(f.slope(w)),
               "%s law not finite at w = %g: T = %g, dT/dw = %g", which, w, f.torque(w),
               f.slope(w));
  }
}

void check_model(const plant::Model& m) {
  const int n = m.elements();
  FUZZ_CHECK(n >= 1 && n <= 10000, "%d elements", n);
  const auto un = static_cast<size_t>(n);
  FUZZ_CHECK(m.j.size() == un && m.c.size() == un && m.v.size() == un && m.section.size() == un,
             "per-element vectors of different sizes");
  FUZZ_CHECK(!m.section_names.empty(), "no section names");
  for (size_t i = 0; i < un; ++i) {
    FUZZ_CHECK(pos(m.k[i]) && pos(m.j[i]) && nonneg(m.c[i]) && nonneg(m.v[i]),
               "element %zu: k %g j %g c %g v %g", i, m.k[i], m.j[i], m.c[i], m.v[i]);
    FUZZ_CHECK(m.section[i] >= 0 && static_cast<size_t>(m.section[i]) < m.section_names.size(),
               "element %zu: section %d", i, m.section[i]);
  }
  FUZZ_CHECK(pos(m.element_length) && pos(m.string_length) && pos(m.impedance),
             "element_length %g string_length %g impedance %g", m.element_length,
             m.string_length, m.impedance);
  const auto& d = m.drive;
  FUZZ_CHECK(pos(d.slew_limit) && pos(d.inertia) && pos(d.torque_limit) && pos(d.kp) &&
                 pos(d.ki),
             "drive: slew %g inertia %g torque_limit %g kp %g ki %g", d.slew_limit, d.inertia,
             d.torque_limit, d.kp, d.ki);
  check_law(m.nominal.bit, "bit");
  const auto& wn = m.nominal.wall_normal;
  const auto& wr = m.nominal.wall_radius;
  FUZZ_CHECK(wn.size() == wr.size() && (wn.empty() || wn.size() == un),
             "wall vectors: %zu normals, %zu radii, %d elements", wn.size(), wr.size(), n);
  if (!wn.empty()) {
    check_law(m.nominal.wall, "wall");
    for (size_t i = 0; i < wn.size(); ++i)
      FUZZ_CHECK(nonneg(wn[i]) && nonneg(wr[i]) && (wn[i] == 0 || wr[i] > 0),
                 "element %zu: wall normal %g radius %g", i, wn[i], wr[i]);
  }
}

void check_error(const InputError& e) {
  FUZZ_CHECK(!e.where().empty() && std::string_view(e.what()).size() > e.where().size() + 2,
             "InputError without a location or a reason: \"%s\"", e.what());
}

template <class F>
void expect_only_input_errors(const char* what, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    fuzz_note("  %s: refused: %s", what, e.what());
    check_error(e);
  } catch (const std::exception& e) {
    FUZZ_CHECK(false, "%s threw %s: %s", what, typeid(e).name(), e.what());
  } catch (...) {
    FUZZ_CHECK(false, "%s threw a non-std exception", what);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  expect_only_input_errors("ConfigDoc::parse + loaders", [&] {
    const ConfigDoc doc = ConfigDoc::parse(text, "fuzz.toml");
    std::string canonical;
    expect_only_input_errors("load_model", [&] {
      const plant::Model m = plant::load_model(doc.root());
      fuzz_note("  loaded: %d elements", m.elements());
      check_model(m);
      canonical = plant::canonical_model_text(m);
      FUZZ_CHECK(!canonical.empty(), "empty canonical text");
    });
    if (!canonical.empty()) {
      const plant::Model again = plant::load_model(ConfigDoc::parse(text, "fuzz.toml").root());
      FUZZ_CHECK(plant::canonical_model_text(again) == canonical, "loading is not deterministic");
    }
    expect_only_input_errors("load_sim_options", [&] {
      const plant::SimOptions o = plant::load_sim_options(doc.root());
      FUZZ_CHECK(o.rtol >= 1e-12 && o.rtol <= 1e-2 && o.atol_speed >= 1e-14 &&
                     o.atol_speed <= 1.0 && o.atol_twist >= 1e-16 && o.atol_twist <= 1.0 &&
                     o.output_step >= 1e-4 && o.output_step <= 1.0 && o.max_steps >= 10 &&
                     o.max_steps <= 10000000,
                 "sim options out of range: rtol %g atol %g/%g step %g max_steps %ld", o.rtol,
                 o.atol_speed, o.atol_twist, o.output_step, o.max_steps);
    });
  });
  return 0;
}
