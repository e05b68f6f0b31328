// `stickslip linearize`: A, B, C, D of the string about steady rotation, and its modes.
#include <cstdio>

#include "command.hpp"
#include "stickslip/common/atomic_file.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/common/json_writer.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/linearize.hpp"

namespace stickslip::cli {
namespace {

struct Args {
  std::string config, json;
  double omega = 10;
};

void matrix(JsonWriter& j, const char* name, const Eigen::MatrixXd& M) {
  j.key(name).begin_array();
  for (int r = 0; r < M.rows(); ++r) {
    j.begin_array();
    for (int c = 0; c < M.cols(); ++c) j.value(M(r, c));
    j.end_array();
  }
  j.end_array();
}

// The soft-string prediction at steady rotation (Coulomb friction: mu N r on the wall and bit).
void print_torque_drag(const plant::WellConfig& w) {
  const plant::TorqueDrag td = plant::torque_and_drag(w);
  const double md = w.string_length();
  int contacts = 0;
  for (double n : td.normal) contacts += n > 0;
  std::printf("%-34s %.0f m md, %.0f m tvd, %d of %zu elements on the wall\n",
              "well (soft-string T&D)", md, plant::tvd_at(w.well->survey, md), contacts,
              td.normal.size());
  std::printf("%-34s %.1f kN (weight on bit %.1f kN)\n", "hook load, rotating", td.hook_load / 1e3,
              w.bit.normal / 1e3);
  std::printf("%-34s %.1f N m (wall %.1f + bit %.1f)\n", "surface torque, T&D", td.surface_torque,
              td.wall_torque, td.surface_torque - td.wall_torque);
}

void run(const Args& a) {
  const ConfigDoc doc = ConfigDoc::load(a.config);
  const plant::WellConfig well = plant::load_well_config(doc.root());
  const plant::Model model = plant::build_model(well);
  const plant::LinearModel lm = plant::linearize(model, model.nominal, a.omega);
  const auto modes = plant::modes(lm.A);
  const auto fixed = plant::fixed_top_frequencies(model);
  const double slope = model.nominal.bit.slope(a.omega);
  std::printf("%-34s %s (%d states)\n", "config", a.config.c_str(), model.states());
  std::printf("%-34s %.3f rad/s\n", "operating point", a.omega);
  std::printf("%-34s %.1f N m\n", "surface torque there", lm.y0(1));
  if (well.well) print_torque_drag(well);
  std::printf("%-34s %.2f N m s/rad%s\n", "bit friction slope dT/dw", slope,
              slope < 0 ? " (negative: velocity weakening)" : "");
  std::printf("%-34s %.4f rad/s  (period %.3f s)\n", "1st natural freq., top fixed", fixed[0],
              2 * M_PI / fixed[0]);
  std::printf("lowest modes of A (speed input at the top):\n  %10s %10s %10s\n", "rad/s",
              "period s", "damping");
  for (size_t i = 0; i < std::min<size_t>(modes.size(), 6); ++i)
    std::printf("  %10.4f %10.4f %10.4f\n", modes[i].frequency, modes[i].period(),
                modes[i].damping);
  if (!a.json.empty()) {
    JsonWriter j;
    j.begin_object().field("config", a.config).field("omega", a.omega);
    j.field("state_order", "w_1..w_n, phi_1..phi_n (eq. 3.27), then w_td, xi with a PI drive");
    j.field("outputs", "bit speed [rad/s], surface torque [N m]");
    matrix(j, "A", lm.A);
    matrix(j, "B", lm.B);
    matrix(j, "C", lm.C);
    matrix(j, "D", lm.D);
    j.key("natural_frequencies_fixed_top").value(fixed);
    if (well.well) {
      const plant::TorqueDrag td = plant::torque_and_drag(well);
      j.field("hook_load", td.hook_load).field("surface_torque_td", td.surface_torque);
      j.key("wall_normal").value(td.normal);
    }
    j.key("modes").begin_array();
    for (const auto& m : modes)
      j.begin_object().field("frequency", m.frequency).field("damping", m.damping).end_object();
    j.end_array().end_object();
    write_file_atomic(a.json, j.str() + "\n");
  }
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("linearize", "linear model about steady rotation, and modes");
  add_config(*sub, a->config);
  sub->add_option("--at", a->omega, "operating point: steady speed [rad/s]")->required();
  sub->add_option("--json", a->json, "write A, B, C, D and the natural frequencies as JSON");
  sub->footer("Examples:\n"
              "  build/tools/stickslip linearize config/thesis-1200m.toml --at 7\n"
              "  build/tools/stickslip linearize config/field-1200m.toml --at 10 --json lin.json\n"
              "  build/tools/stickslip linearize config/deviated-3000m.toml --at 10   # + hook load, T&D torque");
  sub->callback([a] { run(*a); });
}
STICKSLIP_COMMAND(setup);

}  // namespace
}  // namespace stickslip::cli
