// stickslipd's tick (daemon::Core with the real OptimizerSolver and ControllerSet) in a closed
// loop in process with the full-order plant (CVODE), through frames in memory: the model bank
// over depth (a depth change mid-run: the NMPC's switch to the neighbouring model is bumpless,
// and it cures stick-slip on either side) and the model-mismatch check (a plant 30 % longer
// than the commissioned model raises the flag; the right one does not).
//
// The models are today's commissioning (the ctest fixture `model_bank`: `stickslip commission
// config/thesis-1200m.toml --depths 1400 --out BANK_DIR`): members at 1204 m (the config's own
// string, 43 elements) and 1400 m (50 elements). Timing: lockstep in process (the plant waits for
// each tick; no loop delay), solver budget lifted as `stickslipd --lockstep` does.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <memory>
#include <vector>

#include "stickslip/common/config_reader.hpp"
#include "stickslip/daemon/config.hpp"
#include "stickslip/daemon/controllers.hpp"
#include "stickslip/daemon/core.hpp"
#include "stickslip/daemon/model_bank.hpp"
#include "stickslip/model/artifact.hpp"
#include "stickslip/model/bank.hpp"
#include "stickslip/plant/config.hpp"
#include "stickslip/plant/depth.hpp"
#include "stickslip/plant/metrics.hpp"
#include "stickslip/plant/simulator.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"
#include "tick_probe.hpp"

using namespace stickslip;
using daemon::supervisor::Mode;

namespace {

constexpr double kPeriod = 0.02;  // the controllers' period (config/controllers.toml)
const std::string kSource = STICKSLIP_SOURCE_DIR;

// The bus between the tick and the plant: frames the plant and the panel sent, and what the
// tick sent back (setpoints, status).
class LoopBus final : public daemon::Bus {
 public:
  bool recv(can_frame& f) noexcept override {
    if (rx.empty()) return false;
    f = rx.front();
    rx.pop_front();
    return true;
  }
  void send(const can_frame& f) noexcept override {
    const canid_t id = f.can_id & CAN_SFF_MASK;
    if (id == proto::SpeedSetpoint::kId) {
      proto::SpeedSetpoint sp;
      if (proto::decode(f, sp) == proto::DecodeResult::Ok) setpoint = sp.speed, have_setpoint = true;
    } else if (id == proto::ControllerStatus::kId) {
      proto::ControllerStatus st;
      if (proto::decode(f, st) == proto::DecodeResult::Ok) status = st;
    }
  }
  std::deque<can_frame> rx;
  double setpoint = 0;
  bool have_setpoint = false;
  proto::ControllerStatus status{};
};

// The driller panel's state.
struct Panel {
  bool enable = false;
  double target = 7, top_drive = 7, depth = 0;
};

struct Sample {
  double t, bit_speed, setpoint;
  bool sent, mismatch;
  int controller, model;  // model: the member for the depth (Core::model_index)
  int in_use;             // the member the NMPC answered with (Core::model_in_use)
  uint64_t limited, misses;
  double period, residual, torque;
  double est0, est1;  // members 0 and 1's estimates after the tick
};

// stickslipd's daemon config with the well and the models of the test.
daemon::DaemonConfig daemon_config(const std::string& artifact_dir, bool bank, bool fallback) {
  daemon::DaemonConfig c = daemon::load_daemon_config(
      kSource + "/config/stickslipd.toml", {kSource + "/config/thesis-1200m.toml", artifact_dir, {}});
  c.bank = bank ? std::string(artifact_dir) : std::string();
  c.settings.nmpc.max_time = c.settings.linear_mpc.max_time = 5.0;  // lockstep
  c.delay_compensation = false;
  c.drive_latency = 0;
  c.mismatch_fallback = fallback;
  return c;
}

class Loop {
 public:
  // plant_depth: the simulated string's bit depth (the config's own when 0).
  Loop(daemon::DaemonConfig cfg, double plant_depth)
      : cfg_(std::move(cfg)),
        doc_(ConfigDoc::load(cfg_.well)),
        well_(plant::load_model(doc_.root())),
        so_(plant::load_sim_options(doc_.root())),
        models_(daemon::load_models(cfg_, well_,
                                    model::load_artifact(cfg_.artifact, model::config_hash(well_)))),
        ctl_(cfg_, well_, models_.artifacts, models_.models.own) {
    core_ = std::make_unique<daemon::Core<daemon::OptimizerSolver>>(
        cfg_, well_.drive.inertia, bus_, ctl_.laws(), ctl_.fallback(), ctl_.solver(),
        models_.models);
    set_plant(plant_depth > 0 ? plant_depth : well_.string_length, true);
  }

  // Moves the simulated bit to `depth`: the string cut or extended at the top. New top
  // elements take the old top element's speed and twist (the same torque through them).
  void set_plant(double depth, bool from_rest = false) {
    auto m = std::make_unique<plant::Model>(plant::well_at_depth(well_)->at(depth));
    auto sim = std::make_unique<plant::Simulator>(*m, so_);
    if (from_rest) {
      sim->reset_rest();
    } else {
      sim->reset(plant::state_at_depth(sim_->model(), sim_->state(), *m), sim_->command(),
                 sim_->time());
    }
    sims_.push_back(std::move(sim));
    plants_.push_back(std::move(m));
    sim_ = sims_.back().get();
  }

  // One controller period: the plant's two 10 ms steps, their status frames and the panel's
  // command, then the tick.
  Sample tick() {
    const bool engaged = bus_.have_setpoint && core_->setpoint_sent_last_tick();
    const double u = engaged ? bus_.setpoint : panel.top_drive;
    for (int k = 0; k < 2; ++k) {
      REQUIRE(sim_->step(0.01, u) == plant::SimStatus::Ok);
      proto::TopDriveStatus s;
      s.speed = sim_->outputs().top_drive_speed;
      s.motor_torque = sim_->outputs().surface_torque;
      s.status_word = proto::TopDriveStatus::kStatusWordEnabled;
      push(s, c_status_++);
    }
    proto::DrillerCommand d;
    d.enable = panel.enable;
    d.mode_request = panel.enable ? proto::ControllerMode::Active : proto::ControllerMode::Standby;
    d.controller_request = proto::ControllerKind::Nmpc;
    d.target_bit_speed = panel.target;
    d.bit_depth = panel.depth;
    push(d, c_drill_++);
    const int64_t now = static_cast<int64_t>(std::llround(sim_->time() * 1e9));
    testing::AllocProbe::arm();  // the tick thread allocates nothing, switch or not
    core_->tick(now, runtime::now_ns() + 5 * runtime::kNsPerSec, 0);
    testing::AllocProbe::disarm();
    tick_allocations += testing::AllocProbe::count();
    if (!core_->setpoint_sent_last_tick()) bus_.have_setpoint = false;
    return {sim_->time(), sim_->outputs().bit_speed, bus_.setpoint,
            core_->setpoint_sent_last_tick(), bus_.status.model_mismatch,
            static_cast<int>(bus_.status.active_controller), core_->model_index(), core_->model_in_use(),
            core_->guard().limited(), core_->stats().misses, core_->mismatch().measured_period(),
            core_->mismatch().residual(), sim_->outputs().surface_torque,
            ctl_.solver()->member_estimate(0), ctl_.solver()->member_estimate(1)};
  }

  // Runs to time t, recording every tick.
  void run_to(double t) {
    while (sim_->time() < t - 1e-9) trace.push_back(tick());
  }
  ~Loop() {
    if (const char* f = std::getenv("MODEL_BANK_TRACE")) {
      FILE* o = std::fopen(f, "a");
      for (const Sample& s : trace)
        std::fprintf(o, "%.2f %.4f %.4f %d %d %.4f %.4g %.1f\n", s.t, s.bit_speed, s.setpoint,
                     s.mismatch, s.controller, s.period, s.residual, s.torque);
      std::fclose(o);
    }
  }

  Panel panel;
  std::vector<Sample> trace;
  uint64_t tick_allocations = 0;  // operator new on the tick's thread, all ticks
  const daemon::CoreBase& core() const { return *core_; }
  const daemon::BankModels& models() const { return models_.models; }
  double plant_depth() const { return sim_->model().string_length; }

 private:
  template <class Msg>
  void push(const Msg& m, uint8_t ctr) {
    can_frame f;
    REQUIRE(proto::encode(m, ctr, f) == proto::EncodeResult::Ok);
    bus_.rx.push_back(f);
  }
  daemon::DaemonConfig cfg_;
  ConfigDoc doc_;
  plant::Model well_;
  plant::SimOptions so_;
  daemon::LoadedModels models_;
  daemon::ControllerSet ctl_;
  LoopBus bus_;
  std::unique_ptr<daemon::Core<daemon::OptimizerSolver>> core_;
  std::vector<std::unique_ptr<plant::Model>> plants_;
  std::vector<std::unique_ptr<plant::Simulator>> sims_;
  plant::Simulator* sim_ = nullptr;
  uint8_t c_status_ = 0, c_drill_ = 0;
};

struct Window {
  double ssi = 0, mean = 0;
};
Window window(const std::vector<Sample>& tr, double t0, double t1) {
  std::vector<double> w;
  for (const Sample& s : tr)
    if (s.t >= t0 && s.t <= t1) w.push_back(s.bit_speed);
  Window r;
  r.ssi = plant::stick_slip_index(w);
  for (double v : w) r.mean += v / static_cast<double>(w.size());
  return r;
}

// Cured: no stick-slip and the bit at the target within 5 % over the window.
void check_cured(const std::vector<Sample>& tr, double t0, double t1, double target) {
  const Window w = window(tr, t0, t1);
  INFO("bit speed over [" << t0 << ", " << t1 << "] s: SSI " << w.ssi << ", mean " << w.mean);
  CHECK(w.ssi <= 0.1);
  CHECK(std::abs(w.mean - target) <= 0.05 * target);
}
void check_stick_slip(const std::vector<Sample>& tr, double t0, double t1) {
  const Window w = window(tr, t0, t1);
  INFO("bit speed over [" << t0 << ", " << t1 << "] s: SSI " << w.ssi);
  CHECK(w.ssi >= 0.5);
}

double first_raise(const std::vector<Sample>& tr) {
  for (const Sample& s : tr)
    if (s.mismatch) return s.t;
  return -1;
}

}  // namespace

TEST_CASE("model bank: a depth change mid-run switches the NMPC's model bumplessly; cured on each side",
          "[daemon][bank]") {
  daemon::DaemonConfig cfg = daemon_config(BANK_DIR, true, false);
  Loop loop(cfg, 0);
  REQUIRE(loop.models().size() == 2);
  const double d0 = loop.models().depths[0], d1 = loop.models().depths[1];
  REQUIRE(loop.plant_depth() == Approx(d0));
  loop.panel.depth = d0;
  // 1. at the config's own depth: stick-slip from rest at 7 rad/s, the NMPC on at 5 s
  loop.run_to(5.0);
  check_stick_slip(loop.trace, 2.0, 5.0);
  loop.panel.enable = true;
  loop.run_to(20.0);
  check_cured(loop.trace, 15.0, 20.0, 7.0);
  CHECK(loop.core().model_index() == 0);
  // 2. drilled on: the string is longer and the panel reports it, while the NMPC drives
  const size_t at_switch = loop.trace.size();
  const uint64_t limited_before = loop.trace.back().limited, misses_before = loop.trace.back().misses;
  loop.set_plant(d1);
  REQUIRE(loop.plant_depth() == Approx(d1));
  loop.panel.depth = d1;
  loop.run_to(30.0);
  CHECK(loop.core().model_index() == 1);
  CHECK(loop.core().stats().model_switches == 1);
  // bumpless: every setpoint within the slew limit of the one before, and none of them
  // clamped by the guard (the NMPC's own commands stayed within it), no miss, no fallback
  double max_step = 0, estimate_jump = -1;
  for (size_t i = at_switch; i < loop.trace.size(); ++i) {
    const Sample& s = loop.trace[i];
    const Sample& p = loop.trace[i - 1];
    REQUIRE(s.sent);
    REQUIRE(s.controller == static_cast<int>(proto::ControllerKind::Nmpc));
    max_step = std::max(max_step, std::abs(s.setpoint - p.setpoint));
    if (s.in_use != p.in_use) estimate_jump = std::abs(s.est1 - s.est0);
  }
  INFO("largest setpoint step after the switch " << max_step << " rad/s per tick; estimate jump "
                                                 << estimate_jump << " rad/s");
  CHECK(max_step <= cfg.limits.slew * kPeriod + 1e-3);  // 1e-3: the frame's resolution
  CHECK(loop.core().model_in_use() == 1);
  CHECK(estimate_jump >= 0);
  CHECK(estimate_jump <= 0.5);
  CHECK(loop.trace.back().limited == limited_before);
  CHECK(loop.trace.back().misses == misses_before);
  check_cured(loop.trace, 25.0, 30.0, 7.0);
  // 3. at the new depth: stopped and restarted into stick-slip, cured on the new model
  loop.panel.enable = false;
  loop.panel.top_drive = 0;
  loop.run_to(33.0);
  loop.panel.top_drive = 7;
  loop.run_to(38.0);
  check_stick_slip(loop.trace, 35.0, 38.0);
  loop.panel.enable = true;
  loop.run_to(55.0);
  check_cured(loop.trace, 50.0, 55.0, 7.0);
  CHECK(loop.core().model_index() == 1);
  CHECK(loop.tick_allocations == 0);
  INFO("measured period " << loop.core().mismatch().measured_period() << " s, model "
                          << loop.core().mismatch().model_period() << " s, residual "
                          << loop.core().mismatch().residual() << ", reasons "
                          << int(loop.core().mismatch().reasons()));
  CHECK(first_raise(loop.trace) < 0);  // each model matched its string: no mismatch
}

// A depth change 0.4 s into the cure, the bit at 12.8 rad/s and slowing, the plant moved to the
// new member's depth at once: the new member starts from the setpoint in force on its own
// estimate. Bumpless is what the drive and the estimate see: every setpoint within the slew
// limit of the one before, and at the switch the new member's bit-speed estimate within 0.5
// rad/s of the old one's (issue 32). The neighbours' tracking ([daemon] bank_track_neighbours)
// gives it an estimate, and the switch waits (at most bank_switch_wait_s) for the two to agree:
// switched at once, they were 2.0 rad/s apart here (2.4 at 5.5 s; the two models, 8 % of the
// string apart, disagree in a transient). Without the tracking the new member starts from a
// steady state at the setpoint: 7.1 rad/s off, the second case.
struct MidCureSwitch {
  double max_step = 0, moved = 0, estimate_jump = -1, bit_at_switch = 0, t_switch = -1;
  uint64_t limited_before = 0;  // speed-guard limitings before the depth change
};
MidCureSwitch switch_mid_cure(Loop& loop, double t_change) {
  const double d1 = loop.models().depths[1];
  loop.panel.depth = loop.models().depths[0];
  loop.run_to(5.0);
  loop.panel.enable = true;
  loop.run_to(t_change);
  const size_t at_change = loop.trace.size();
  MidCureSwitch r;
  r.limited_before = loop.trace.back().limited;
  loop.set_plant(d1);
  loop.panel.depth = d1;
  loop.run_to(25.0);
  for (size_t i = at_change; i < loop.trace.size(); ++i) {
    const Sample& s = loop.trace[i];
    const Sample& p = loop.trace[i - 1];
    REQUIRE(s.sent);
    const double step = std::abs(s.setpoint - p.setpoint);
    r.max_step = std::max(r.max_step, step);
    if (i < at_change + 50) r.moved += step;
    if (s.in_use != p.in_use) {  // after the tick both members have an estimate: the jump
      r.estimate_jump = std::abs(s.est1 - s.est0);
      r.bit_at_switch = s.bit_speed;
      r.t_switch = s.t;
    }
  }
  return r;
}

TEST_CASE("model bank: a depth change while the NMPC is still curing stays within the slew limit"
          " and the estimate within 0.5 rad/s",
          "[daemon][bank]") {
  daemon::DaemonConfig cfg = daemon_config(BANK_DIR, true, false);
  REQUIRE(cfg.bank_track_neighbours);  // the shipped setting
  Loop loop(cfg, 0);
  const MidCureSwitch r = switch_mid_cure(loop, 5.4);
  CHECK(loop.core().model_in_use() == 1);
  INFO("after the change: largest step " << r.max_step << " rad/s per tick, " << r.moved
                                         << " rad/s moved in 1 s; switched at " << r.t_switch
                                         << " s, estimate jump " << r.estimate_jump << " rad/s (bit at "
                                         << r.bit_at_switch << ")");
  REQUIRE(r.t_switch > 0);
  CHECK(r.t_switch <= 5.4 + cfg.bank_switch_wait);
  CHECK(r.max_step <= cfg.limits.slew * kPeriod + 1e-3);
  CHECK(r.estimate_jump <= 0.5);
  CHECK(loop.trace.back().limited == r.limited_before);
  check_cured(loop.trace, 20.0, 25.0, 7.0);
}

TEST_CASE("model bank: a bank whose neighbours do not track jumps the estimate at a mid-cure switch",
          "[daemon][bank]") {
  daemon::DaemonConfig cfg = daemon_config(BANK_DIR, true, false);
  cfg.bank_track_neighbours = false;
  Loop loop(cfg, 0);
  const MidCureSwitch r = switch_mid_cure(loop, 5.4);
  INFO("switched at " << r.t_switch << " s, estimate jump " << r.estimate_jump << " rad/s (bit at "
                      << r.bit_at_switch << ")");
  REQUIRE(r.t_switch > 0);
  CHECK(r.estimate_jump > 0.5);  // the bumpless test above fails on it
}

// The cure scenario (config/scenarios/cure.toml): stick-slip at 7 rad/s from rest, the NMPC on
// at 10 s. The flag must be up within 12 s of the start (the stated bound: stick-slip needs
// about 0.5 s to start, the first cycle from rest is not a measurement, then two consecutive
// periods of about 2.4 s and the 1 s hold), and the impedance law then drives
// ([daemon] mismatch_fallback). At the model's own depth it must stay down all run.
TEST_CASE("model mismatch: a plant 30 % longer than the model raises the flag; the right one does not",
          "[daemon][mismatch]") {
  const double kRaiseBy = 12.0;
  daemon::DaemonConfig cfg = daemon_config(BANK_DIR, false, true);
  const ConfigDoc doc = ConfigDoc::load(cfg.well);
  const double own = plant::load_model(doc.root()).string_length;
  SECTION("plant 30 % longer: flagged, and the baseline (here impedance) takes over") {
    Loop longer(cfg, 1.3 * own);
    INFO("plant " << longer.plant_depth() << " m, model " << own << " m");
    longer.run_to(10.0);
    longer.panel.enable = true;
    longer.run_to(25.0);
    const double t = first_raise(longer.trace);
    INFO("mismatch raised at " << t << " s; measured period " << longer.core().mismatch().measured_period()
                               << " s, model " << longer.core().mismatch().model_period() << " s");
    CHECK(t > 0);
    CHECK(t <= kRaiseBy);
    CHECK(longer.trace.back().mismatch);
    CHECK(longer.trace.back().controller == static_cast<int>(proto::ControllerKind::Impedance));
  }
  SECTION("plant 30 % longer, the well's baseline stiff-pi: the baseline takes over, not impedance") {
    cfg.baseline = static_cast<int>(proto::ControllerKind::StiffPi);
    Loop longer(cfg, 1.3 * own);
    longer.run_to(10.0);
    longer.panel.enable = true;
    longer.run_to(25.0);
    CHECK(longer.trace.back().mismatch);
    CHECK(longer.trace.back().controller == static_cast<int>(proto::ControllerKind::StiffPi));
  }
  SECTION("plant at the model's depth: not flagged") {
    Loop loop(cfg, 0);
    loop.run_to(10.0);
    loop.panel.enable = true;
    loop.run_to(25.0);
    INFO("measured period " << loop.core().mismatch().measured_period() << " s, model "
                            << loop.core().mismatch().model_period() << " s, residual "
                            << loop.core().mismatch().residual());
    CHECK(loop.core().mismatch().measured_period() > 0);  // it did measure, and found it right
    CHECK(first_raise(loop.trace) < 0);
    CHECK(loop.trace.back().controller == static_cast<int>(proto::ControllerKind::Nmpc));
    check_cured(loop.trace, 20.0, 25.0, 7.0);
  }
}

TEST_CASE("well at depth: the top section cut or extended in whole elements", "[daemon][bank]") {
  const ConfigDoc doc = ConfigDoc::load(kSource + "/config/thesis-1200m.toml");
  const plant::Model base = plant::load_model(doc.root());
  const auto well = plant::well_at_depth(base);
  REQUIRE(well->own_depth() == Approx(1204.0));  // 42 drill-pipe + 1 BHA elements of 28 m
  const plant::Model deeper = well->at(1400.0);  // (1400 - 28) / 28 = 49 pipe elements
  CHECK(deeper.elements() == 50);
  CHECK(deeper.string_length == Approx(1400.0));
  CHECK(deeper.section.back() == 1);                 // the BHA stays at the bottom
  CHECK(deeper.k.back() == base.k.back());
  CHECK(deeper.k.front() == base.k.front());         // pipe added at the top
  const plant::Model shorter = well->at(1000.0);     // round(972 / 28) = 35 pipe elements
  CHECK(shorter.elements() == 36);
  CHECK(shorter.string_length == Approx(1008.0));
  CHECK(well->at(1204.0).k == base.k);
  CHECK_THROWS_WITH(well->at(10.0), Catch::Contains("needs at least one element"));
  // a running state carried over: below, the elements keep theirs; new top ones copy the top
  std::vector<double> x(static_cast<size_t>(base.states()));
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  const std::vector<double> y = plant::state_at_depth(base, x.data(), deeper);
  const plant::Layout lb = plant::Layout::of(base), ld = plant::Layout::of(deeper);
  CHECK(y[static_cast<size_t>(ld.w(ld.n - 1))] == x[static_cast<size_t>(lb.w(lb.n - 1))]);
  CHECK(y[static_cast<size_t>(ld.phi(0))] == x[static_cast<size_t>(lb.phi(0))]);
  CHECK(y[static_cast<size_t>(ld.w(7))] == x[static_cast<size_t>(lb.w(0))]);
}

TEST_CASE("model choice by depth: nearest member, with hysteresis past the midpoint", "[daemon][bank]") {
  daemon::BankModels b;
  b.depths = {1000, 1250, 1500};
  b.periods = {1, 1, 1};
  const double h = 0.1;  // 25 m past the 1125 m midpoint
  CHECK(daemon::choose_model(b, 0, 1140, h) == 0);
  CHECK(daemon::choose_model(b, 0, 1160, h) == 1);
  CHECK(daemon::choose_model(b, 1, 1110, h) == 1);  // back only 25 m below the midpoint
  CHECK(daemon::choose_model(b, 1, 1090, h) == 0);
  CHECK(daemon::choose_model(b, 0, 2000, h) == 2);  // a jump goes straight to the nearest
  CHECK(daemon::choose_model(b, 2, 0, h) == 2);     // not reported: keep
}

TEST_CASE("bank index: bad files are refused naming the key", "[daemon][bank]") {
  const std::string head = "format = 1\nconfig_name = \"w\"\nconfig_hash = \"abc\"\nown_depth = 1204\n";
  const std::string m1 = "[[model]]\ndepth = 1204\ndir = \".\"\nconfig_hash = \"abc\"\norder = 4\nperiod = 1.8\nfit = 99\n";
  const std::string m0 = "[[model]]\ndepth = 1000\ndir = \"d\"\nconfig_hash = \"x\"\norder = 4\nperiod = 1.5\nfit = 99\n";
  CHECK(model::parse_bank(head + m0 + m1, "bank.toml", "abc").models.size() == 2);
  CHECK_THROWS_WITH(model::parse_bank(head + m1 + m0, "bank.toml", "abc"),
                    Catch::Contains("depth") && Catch::Contains("ascend"));
  CHECK_THROWS_WITH(model::parse_bank(head + m1, "bank.toml", "other"),
                    Catch::Contains("config_hash"));
  CHECK_THROWS_WITH(model::parse_bank(head, "bank.toml", ""), Catch::Contains("model"));
  std::string bad = m0;
  bad.replace(bad.find("\"d\""), 3, "\"../x\"");
  CHECK_THROWS_WITH(model::parse_bank(head + bad + m1, "bank.toml", ""), Catch::Contains("dir"));
}

TEST_CASE("stickslipd refuses a bank member that does not match the well at its depth", "[daemon][bank]") {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() / ("model_bank_edit_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::copy(BANK_DIR, tmp, fs::copy_options::recursive);
  // the index says the member is at 1428 m (51 elements): its artifact is of the 1400 m string
  std::string text;
  {
    std::ifstream in(tmp / model::kBankFileName);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t at = text.find("depth = 1400");
  REQUIRE(at != std::string::npos);
  text.replace(at, 12, "depth = 1428");
  std::ofstream(tmp / model::kBankFileName) << text;
  daemon::DaemonConfig cfg = daemon_config(tmp.string(), true, false);
  const ConfigDoc doc = ConfigDoc::load(cfg.well);
  const plant::Model well = plant::load_model(doc.root());
  const auto own = model::load_artifact(cfg.artifact, model::config_hash(well));
  CHECK_THROWS_WITH(daemon::load_models(cfg, well, own),
                    Catch::Contains("depth-1400m") && Catch::Contains("config_hash"));
  fs::remove_all(tmp);
}
