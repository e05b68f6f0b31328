// Micro-benchmark + bit hash of the NMPC cost on the thesis grid (h1, not in the repo).
#include <time.h>
#include <cstdio>
#include <cstring>
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <vector>
#include <algorithm>
#include "stickslip/control/factory.hpp"
#include "stickslip/control/nmpc.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/common/config_reader.hpp"
using namespace stickslip;
static double cpu() { timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static uint64_t h = 1469598103934665603ull;
static void mix(double d) { uint64_t b; std::memcpy(&b, &d, 8); for (int i = 0; i < 8; ++i) { h ^= (b >> (8 * i)) & 255; h *= 1099511628211ull; } }
int main(int argc, char** argv) {
  const char* cfg = argv[1]; const char* artp = argv[2]; int moves = argc > 3 ? atoi(argv[3]) : 3;
  const ConfigDoc doc = ConfigDoc::load(cfg);
  const plant::Model pm = plant::load_model(doc.root());
  std::filesystem::path ap = artp; if (std::filesystem::is_directory(ap)) ap /= model::kArtifactFileName;
  const model::Artifact art = model::load_artifact(ap, model::config_hash(pm));
  control::ControllerSettings cs = control::load_controller_settings(std::string(STICKSLIP_SOURCE_DIR) + "/config/controllers.toml");
  if (moves > 0) cs.nmpc.blocks.assign(moves, 4.5 / moves);
  control::InternalModels im{&art.nonlinear, &art.linear};
  control::Limits l; l.slew = 10; l.omega_max = cs.omega_max;
  auto c = control::make_controller("nmpc", cs, pm, im, l);
  auto* nm = dynamic_cast<control::Nmpc*>(c.get());
  const int m = nm->moves();
  std::vector<double> p(m), g(m);
  // hash over several starts and plans
  uint32_t rng = 12345; auto rnd = [&] { rng = rng * 1664525u + 1013904223u; return (rng >> 8) / 16777216.0; };
  for (double sp : {3.0, 5.0, 7.0, 10.0, 15.0}) {
    control::Measurement me; me.top_drive_speed = sp; nm->reset(me, sp, sp);
    for (int k = 0; k < 60; ++k) {
      for (int j = 0; j < m; ++j) p[j] = std::clamp(sp + 8.0 * (rnd() - 0.5) * (j + 1), 0.0, 20.0);
      mix(nm->evaluate(p.data(), nullptr));
      mix(nm->evaluate(p.data(), g.data())); for (double v : g) mix(v);
      p[0] += 0.1; mix(nm->evaluate(p.data(), g.data())); for (double v : g) mix(v);
    }
  }
  std::printf("hash %016llx kernel %s\n", (unsigned long long)h, nm->kernel_shape());
  // timing: alternate two plans; forward only and with gradient; best of batches
  control::Measurement me; me.top_drive_speed = 7; nm->reset(me, 7, 7);
  std::vector<double> p0(m, 7.0), p1(m, 7.5), p2(m, 2.0);
  double bf = 1e9, bg = 1e9, bs = 1e9, sink = 0;
  for (int b = 0; b < 60; ++b) {
    double t0 = cpu();
    for (int i = 0; i < 50; ++i) { sink += nm->evaluate(p0.data(), nullptr); sink += nm->evaluate(p1.data(), nullptr); }
    double t1 = cpu();
    for (int i = 0; i < 50; ++i) { sink += nm->evaluate(p0.data(), g.data()); sink += nm->evaluate(p1.data(), g.data()); }
    double t2 = cpu();
    for (int i = 0; i < 50; ++i) { sink += nm->evaluate(p2.data(), g.data()); sink += nm->evaluate(p1.data(), g.data()); }
    double t3 = cpu();
    bf = std::min(bf, (t1 - t0) / 100); bg = std::min(bg, (t2 - t1) / 100); bs = std::min(bs, (t3 - t2) / 100);
  }
  std::printf("fwd %.2f us  fwd+grad %.2f us  stickslip-plan fwd+grad %.2f us  (sink %g)\n", 1e6 * bf, 1e6 * bg, 1e6 * bs, sink);
}
