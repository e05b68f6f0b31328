// stickslipd's tick (daemon::Core) driven with frames in memory: mode transitions, the deadline
// watchdog with an injected hang, lost plant frames, the setpoint invariant over adversarial
// streams, and the allocation/syscall-free tick.
#include <catch2/catch.hpp>

#include <sys/syscall.h>

#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <thread>

#include "stickslip/control/baselines.hpp"
#include "stickslip/daemon/core.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"
#include "tick_probe.hpp"

using namespace stickslip;
using daemon::supervisor::Mode;

namespace {

constexpr int64_t kPeriod = 20 * runtime::kNsPerMs;

// A preallocated in-memory bus (no syscalls, no allocation in recv/send).
class MemBus final : public daemon::Bus {
 public:
  bool recv(can_frame& f) noexcept override {
    if (rx_head == rx_n) return false;
    f = rx[rx_head++ % rx.size()];
    return true;
  }
  void send(const can_frame& f) noexcept override {
    if ((f.can_id & CAN_SFF_MASK) == proto::SpeedSetpoint::kId) {
      proto::SpeedSetpoint sp;
      // No Catch assertions here: they would write (a syscall) on the probed thread under -s.
      if (proto::decode(f, sp) != proto::DecodeResult::Ok) ++bad_setpoints;
      last_setpoint = sp.speed;
      ++setpoints;
    }
    if ((f.can_id & CAN_SFF_MASK) == proto::ControllerStatus::kId) {
      proto::ControllerStatus st;
      if (proto::decode(f, st) == proto::DecodeResult::Ok) last_status = st;
      ++statuses;
    }
    if ((f.can_id & CAN_SFF_MASK) == proto::SupervisorStatus::kId) {
      proto::SupervisorStatus ss;
      if (proto::decode(f, ss) == proto::DecodeResult::Ok) last_supervisor = ss;
      ++supervisor_statuses;
    }
  }
  void push(const can_frame& f) noexcept { rx[rx_n++ % rx.size()] = f; }
  int64_t status_age_ns() const noexcept override { return age_ns; }
  int64_t age_ns = 0;
  std::array<can_frame, 1024> rx{};
  std::size_t rx_head = 0, rx_n = 0;
  double last_setpoint = -1;
  uint64_t setpoints = 0, statuses = 0, bad_setpoints = 0, supervisor_statuses = 0;
  proto::ControllerStatus last_status{};
  proto::SupervisorStatus last_supervisor{};
};

struct FakeSolver final {
  using Job = daemon::SolveJob;
  using Answer = daemon::SolveAnswer;
  std::atomic<int> mode{0};  // 0 ok, 1 hang, 2 garbage
  std::atomic<bool> release{false};
  std::mt19937_64 rng{3};
  std::atomic<double> measured_delay{-1};  // of the last job
  std::atomic<double> bit_variance{0};     // answered with a converged variance of 4
  void solve(const daemon::SolveJob& j, daemon::SolveAnswer& a,
             const daemon::supervisor::SolveContext&) noexcept {
    a = daemon::SolveAnswer{};
    measured_delay = j.m.measured_delay;
    a.bit_variance = bit_variance;
    a.bit_variance_converged = 4.0;
    if (mode == 1)
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    a.plan.length = 4;
    for (int i = 0; i < 4; ++i) a.plan.u[static_cast<std::size_t>(i)] = j.target;
    if (mode == 2) {
      const double bad[] = {std::nan(""), 1e300, -1e300, std::numeric_limits<double>::infinity(),
                            -5.0, 1e6};
      for (auto& u : a.plan.u) u = bad[rng() % 6];
      const daemon::supervisor::PlanStatus statuses[] = {daemon::supervisor::PlanStatus::Failed,
                                                          daemon::supervisor::PlanStatus::Ok,
                                                          daemon::supervisor::PlanStatus::Ok};
      a.plan.status = statuses[rng() % 3];
      if (rng() % 2) a.plan.u[0] = std::uniform_real_distribution<double>(-100, 100)(rng);
    }
  }
};

using Core = daemon::Core<FakeSolver>;

struct Rig {
  daemon::DaemonConfig cfg;
  MemBus bus;
  control::Limits lim;
  std::unique_ptr<control::SoftSpeed> soft, fb;
  std::unique_ptr<control::StiffPi> stiff;
  std::shared_ptr<FakeSolver> solver = std::make_shared<FakeSolver>();
  std::unique_ptr<Core> core;
  uint8_t c_status = 0, c_drill = 0;
  int64_t now = 1'000'000'000;
  explicit Rig(int controller, double drive_latency = 0, bool delay_compensation = true,
               bool no_model = false) {
    cfg.no_model = no_model;
    cfg.drive_latency = drive_latency;
    cfg.delay_compensation = delay_compensation;
    cfg.settings.period = 0.02;
    cfg.limits.omega_max = 25;
    cfg.limits.slew = 10;
    cfg.controller = controller;
    cfg.target = 7;
    cfg.baseline = static_cast<int>(proto::ControllerKind::StiffPi);  // the law built here
    lim = cfg.limits;
    control::SoftSpeedConfig sc;
    sc.impedance = 339;
    sc.period = 1.8;
    soft = std::make_unique<control::SoftSpeed>(0.02, lim, sc);
    fb = std::make_unique<control::SoftSpeed>(0.02, lim, sc);
    stiff = std::make_unique<control::StiffPi>(0.02, lim);
    core = std::make_unique<Core>(cfg, 2900.0, bus,
                                  std::array<control::Controller*, 5>{nullptr, soft.get(), nullptr,
                                                                      nullptr, stiff.get()},
                                  *fb, solver);
  }
  void status(double speed, double torque) {
    proto::TopDriveStatus s;
    s.speed = speed;
    s.motor_torque = torque;
    s.status_word = proto::TopDriveStatus::kStatusWordEnabled;
    can_frame f;
    if (proto::encode(s, c_status++, f) != proto::EncodeResult::Ok) return;
    bus.push(f);
  }
  void driller(bool enable, int controller, double target) {
    proto::DrillerCommand d;
    d.enable = enable;
    d.mode_request = enable ? proto::ControllerMode::Active : proto::ControllerMode::Standby;
    d.controller_request = static_cast<proto::ControllerKind>(controller);
    d.target_bit_speed = target;
    can_frame f;
    if (proto::encode(d, c_drill++, f) != proto::EncodeResult::Ok) return;
    bus.push(f);
  }
  // The default budget is generous: these cases test behaviour, and on a loaded machine the
  // worker thread can wait several ms for a CPU (a 5 ms budget then misses; the tick returns
  // as soon as the answer is there, so a long budget costs nothing when it is not needed).
  void tick(int64_t budget = 100 * runtime::kNsPerMs) {
    core->tick(now, runtime::now_ns() + budget, 0);
    now += kPeriod;
  }
};

}  // namespace

TEST_CASE("core: STANDBY -> ACTIVE on the driller's enable, setpoints only when engaged", "[daemon]") {
  Rig r(1);
  for (int k = 0; k < 5; ++k) {
    r.status(7.0, 1800);
    r.tick();
  }
  CHECK(r.core->mode() == Mode::Standby);
  CHECK(r.bus.setpoints == 0);
  CHECK(r.bus.statuses == 5);
  for (int k = 0; k < 20; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 1, 7.0);
    r.tick();
  }
  CHECK(r.core->mode() == Mode::Active);
  CHECK(r.bus.setpoints == 20);
  CHECK(r.bus.last_status.mode == proto::ControllerMode::Active);
  CHECK(r.bus.last_status.active_controller == proto::ControllerKind::Softspeed);
  // Driller disable -> STANDBY, no more setpoints.
  r.status(7.0, 1800);
  r.driller(false, 1, 7.0);
  r.tick();
  CHECK(r.core->mode() == Mode::Standby);
  const auto n = r.bus.setpoints;
  r.status(7.0, 1800);
  r.tick();
  CHECK(r.bus.setpoints == n);
}

// The loop delay's measured part (config.hpp): the status frame's age at the tick plus the
// drive latency, handed to the optimizer with the measurement; nothing when compensation is off.
TEST_CASE("core: the optimizer gets the measured loop delay: status age + drive latency", "[daemon][delay]") {
  const int nmpc = static_cast<int>(proto::ControllerKind::Nmpc);
  for (const bool comp : {true, false}) {
    Rig r(nmpc, 0.007, comp);
    r.bus.age_ns = 3 * runtime::kNsPerMs;
    for (int k = 0; k < 10; ++k) {
      r.status(7.0, 1800);
      if (k % 5 == 0) r.driller(true, nmpc, 7.0);
      r.tick();
    }
    INFO("compensation " << comp);
    REQUIRE(r.core->mode() == Mode::Active);
    CHECK(r.solver->measured_delay.load() == Approx(comp ? 0.010 : 0.0).margin(1e-12));
    daemon::TelemetryRow row;
    bool any = false;
    while (r.core->telemetry().try_pop(row)) any = true;
    REQUIRE(any);
    CHECK(row.status_age_ns == 3 * runtime::kNsPerMs);
    CHECK(row.loop_delay == Approx(comp ? 0.010 : 0.0).margin(1e-12));
  }
}

// Divergence is the bit-speed variance against the estimator's converged one (max_bit_variance_growth
// 25): the 2.9x of ordinary stick-slip keeps the NMPC driving, a blow-up hands over to SoftSpeed.
TEST_CASE("core: estimator divergence judged against its converged variance", "[daemon]") {
  const int nmpc = static_cast<int>(proto::ControllerKind::Nmpc);
  for (const double growth : {2.9, 24.0, 26.0, 1e12}) {
    Rig r(nmpc);
    for (int k = 0; k < 10; ++k) {
      r.status(7.0, 1800);
      if (k % 5 == 0) r.driller(true, nmpc, 7.0);
      r.tick();
    }
    REQUIRE(r.core->mode() == Mode::Active);
    r.solver->bit_variance = growth * 4.0;
    for (int k = 0; k < 5; ++k) {
      r.status(7.0, 1800);
      r.tick();
    }
    INFO("variance " << growth << "x the converged one");
    CHECK(r.core->mode() == (growth > 25.0 ? Mode::Fallback : Mode::Active));
  }
}

// The speed guard in the tick: a stopped string under an NMPC that answers well trips it on the
// tick 1 s after the first that saw it; the baseline law drives (FALLBACK, reported on the bus
// and in telemetry) until the driller changes the target, or disables and re-enables.
TEST_CASE("core: the speed guard leaves the optimizer for the baseline until the target changes", "[daemon][guard]") {
  const int nmpc = static_cast<int>(proto::ControllerKind::Nmpc);
  const int baseline = static_cast<int>(proto::ControllerKind::StiffPi);
  Rig r(nmpc);
  int k = 0;
  auto tick = [&](double speed, double target, bool enable = true) {
    r.status(speed, 1800);
    if (k++ % 5 == 0) r.driller(enable, nmpc, target);
    r.tick();
  };
  for (int i = 0; i < 10; ++i) tick(7.0, 7.0);
  REQUIRE(r.core->mode() == Mode::Active);
  // 50 ticks (1.0 s) below 20 % of the target: still the NMPC.
  for (int i = 0; i < 50; ++i) tick(1.3, 7.0);
  CHECK(r.core->mode() == Mode::Active);
  CHECK(r.core->active_controller() == nmpc);
  const auto sup_before = r.bus.supervisor_statuses;
  // The 51st (1.02 s): the baseline, reported on this tick.
  tick(1.3, 7.0);
  CHECK(r.core->mode() == Mode::Fallback);
  CHECK(r.core->active_controller() == baseline);
  CHECK(r.core->setpoint_sent_last_tick());
  CHECK(r.bus.last_status.mode == proto::ControllerMode::Fallback);
  CHECK(r.bus.last_status.active_controller == proto::ControllerKind::StiffPi);
  CHECK(r.bus.supervisor_statuses == sup_before + 1);  // sent on the transition's tick
  CHECK(r.bus.last_supervisor.last_reason == proto::TransitionReason::SpeedStall);
  CHECK(r.bus.last_supervisor.last_from == proto::ControllerMode::Active);
  CHECK(r.bus.last_supervisor.speed_guard == proto::GuardTrip::Stall);
  CHECK(r.bus.last_supervisor.guard_trips == 1);
  CHECK(r.core->stats().guard_trips == 1);
  daemon::TelemetryRow row;
  while (r.core->telemetry().try_pop(row)) {
  }
  CHECK(row.reason == static_cast<uint8_t>(daemon::supervisor::Reason::SpeedStall));
  CHECK(row.guard == static_cast<uint8_t>(daemon::supervisor::GuardTrip::Stall));
  CHECK(row.source == static_cast<uint8_t>(daemon::supervisor::Source::Baseline));
  CHECK(row.controller == baseline);
  // Cured, with a healthy solver: the baseline stays while the target does.
  for (int i = 0; i < 200; ++i) tick(7.0, 7.0);
  CHECK(r.core->mode() == Mode::Fallback);
  CHECK(r.core->active_controller() == baseline);
  CHECK(r.core->stats().guard_trips == 1);
  // A new target: back to the NMPC on that tick.
  while (k % 5 != 0) tick(7.0, 7.0);
  tick(7.0, 7.5);
  CHECK(r.core->mode() == Mode::Active);
  CHECK(r.core->active_controller() == nmpc);
  CHECK(r.core->last_transition().reason == daemon::supervisor::Reason::TargetChanged);
  // A runaway (above 7.5 + 5) trips it again; disable and re-enable is the other way back.
  for (int i = 0; i < 51; ++i) tick(12.6, 7.5);
  CHECK(r.core->mode() == Mode::Fallback);
  CHECK(r.core->last_transition().reason == daemon::supervisor::Reason::SpeedRunaway);
  CHECK(r.core->stats().guard_trips == 2);
  while (k % 5 != 0) tick(7.5, 7.5);
  tick(7.5, 7.5, false);
  CHECK(r.core->mode() == Mode::Standby);
  while (k % 5 != 0) tick(7.5, 7.5, false);
  tick(7.5, 7.5);
  CHECK(r.core->mode() == Mode::Active);
  CHECK(r.core->active_controller() == nmpc);
  CHECK(r.core->speed_guard().tripped() == daemon::supervisor::GuardTrip::None);
  // A stop asked (target below 2 rad/s): the string may stand still.
  for (int i = 0; i < 200; ++i) tick(0.0, 1.5);
  CHECK(r.core->mode() == Mode::Active);
  CHECK(r.core->stats().guard_trips == 2);
}

// stickslipd --no-model (a well commissioning refused): a driller asking for an optimizer gets
// the baseline law, which sends every setpoint; nothing is handed to the solver.
TEST_CASE("core: without a model an optimizer asked for runs the baseline law", "[daemon][no-model]") {
  const int nmpc = static_cast<int>(proto::ControllerKind::Nmpc);
  const int baseline = static_cast<int>(proto::ControllerKind::StiffPi);
  Rig r(baseline, 0, true, true);
  r.solver->mode = 2;  // a solve would answer garbage: the test fails if one is asked for
  for (int i = 0; i < 100; ++i) {
    r.status(7.0, 1800);
    if (i % 5 == 0) r.driller(true, nmpc, 7.0);
    r.tick();
  }
  CHECK(r.core->mode() == Mode::Active);
  CHECK(r.core->active_controller() == baseline);
  CHECK(r.bus.last_status.active_controller == proto::ControllerKind::StiffPi);
  CHECK(r.core->stats().solver_failures == 0);
  CHECK(r.core->stats().misses == 0);
  CHECK(r.core->stats().fallback_ticks == 0);
  CHECK(r.core->setpoint_sent_last_tick());
  // The same driller request with a model: the NMPC.
  Rig m(baseline);
  for (int i = 0; i < 20; ++i) {
    m.status(7.0, 1800);
    if (i % 5 == 0) m.driller(true, nmpc, 7.0);
    m.tick();
  }
  CHECK(m.core->active_controller() == nmpc);
}

TEST_CASE("core: plant frames lost -> FAULT within 3 periods, back to STANDBY then ACTIVE", "[daemon]") {
  Rig r(4);
  for (int k = 0; k < 10; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 4, 7.0);
    r.tick();
  }
  REQUIRE(r.core->mode() == Mode::Active);
  int detect = -1;
  for (int k = 0; k < 10; ++k) {
    if (k % 5 == 0) r.driller(true, 4, 7.0);
    r.tick();  // no status frames
    if (detect < 0 && r.core->mode() == Mode::Fault) detect = k + 1;
  }
  CHECK(detect > 0);
  CHECK(detect <= 3);
  const auto n = r.bus.setpoints;
  for (int k = 0; k < 30; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 4, 7.0);
    r.tick();
  }
  CHECK(r.core->mode() == Mode::Active);  // FAULT -> STANDBY (10 clean ticks) -> ACTIVE
  CHECK(r.bus.setpoints > n);
}

TEST_CASE("core: bad CRC burst -> FAULT", "[daemon]") {
  Rig r(4);
  for (int k = 0; k < 10; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 4, 7.0);
    r.tick();
  }
  REQUIRE(r.core->mode() == Mode::Active);
  for (int k = 0; k < 15 && r.core->mode() != Mode::Fault; ++k) {
    r.status(7.0, 1800);
    r.bus.rx[(r.bus.rx_n - 1) % r.bus.rx.size()].data[0] ^= 0xFF;  // corrupt the CRC
    if (k % 5 == 0) r.driller(true, 4, 7.0);
    r.tick();
  }
  CHECK(r.core->mode() == Mode::Fault);
}

TEST_CASE("core: a hung solver never stops the setpoints; shifted plan, then SoftSpeed", "[daemon]") {
  Rig r(0);  // NMPC (the fake solver)
  for (int k = 0; k < 10; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 0, 7.0);
    r.tick();
  }
  REQUIRE(r.core->mode() == Mode::Active);
  REQUIRE(r.core->stats().misses == 0);
  r.solver->mode = 1;  // hang from now on
  const auto sent0 = r.bus.setpoints;
  for (int k = 0; k < 50; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 0, 7.0);
    const int64_t t0 = runtime::now_ns();
    r.tick(2 * runtime::kNsPerMs);
    CHECK(runtime::now_ns() - t0 < 15 * runtime::kNsPerMs);  // the tick gives up at its deadline
  }
  CHECK(r.bus.setpoints == sent0 + 50);  // a setpoint every tick
  CHECK(r.core->mode() == Mode::Fallback);
  CHECK(r.core->stats().misses == 50);   // every tick without an answer in time is a miss,
  CHECK(r.core->stats().busy == 49);     // 49 of them because the worker was still busy
  CHECK(r.core->stats().fallback_ticks >= 45);
  CHECK(r.bus.last_status.active_controller == proto::ControllerKind::Softspeed);
  CHECK(r.bus.last_status.mode == proto::ControllerMode::Fallback);
  r.solver->mode = 0;
  r.solver->release = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the hung solve returns (late)
  for (int k = 0; k < 80; ++k) {
    r.status(7.0, 1800);
    if (k % 5 == 0) r.driller(true, 0, 7.0);
    r.tick();
  }
  INFO("misses " << r.core->stats().misses << " busy " << r.core->stats().busy << " failures "
                 << r.core->stats().solver_failures);
  CHECK(r.core->mode() == Mode::Active);  // recovered after recover_ticks good solves
}

TEST_CASE("core: every setpoint finite, in range and slew-limited over adversarial streams", "[daemon][property]") {
  const long ticks = std::getenv("STICKSLIP_PROPERTY_TICKS")
                         ? std::atol(std::getenv("STICKSLIP_PROPERTY_TICKS"))
                         : 1000000;  // issue 7: at least 10^6 steps (2.8 s here)
  std::mt19937_64 rng(11);
  Rig r(0);
  r.solver->mode = 2;
  std::uniform_real_distribution<double> sp(-60, 60), tq(-100000, 100000), tg(0, 50);
  double last = -1;
  long checked = 0;
  for (long k = 0; k < ticks; ++k) {
    const auto before = r.bus.setpoints;
    const unsigned what = static_cast<unsigned>(rng() % 16);
    if (what < 10) r.status(sp(rng), tq(rng));
    if (what == 10 || what == 11 || k % 5 == 0)
      r.driller(rng() % 8 != 0, static_cast<int>(rng() % 5), tg(rng));
    if (what == 12) {  // random junk on our ids
      can_frame f{};
      f.can_id = (rng() % 2) ? proto::TopDriveStatus::kId : proto::DrillerCommand::kId;
      f.len = static_cast<uint8_t>(rng() % 9);
      for (auto& b : f.data) b = static_cast<uint8_t>(rng());
      r.bus.push(f);
    }
    r.tick(200 * runtime::kNsPerUs);
    if (r.bus.setpoints != before) {
      const double u = r.bus.last_setpoint;
      REQUIRE(std::isfinite(u));
      REQUIRE(u >= 0.0);
      REQUIRE(u <= r.cfg.limits.omega_max + 1e-9);
      // Slew against the previous setpoint sent in an unbroken run (quantized to 1e-3 on the bus).
      if (last >= 0) REQUIRE(std::abs(u - last) <= r.cfg.limits.slew * 0.02 + 1.001e-3);
      last = u;
      ++checked;
    } else {
      last = -1;  // not engaged: the next run starts from the measured speed
    }
  }
  INFO("setpoints checked: " << checked);
  CHECK(checked > ticks / 10);
}

TEST_CASE("core: the tick allocates nothing and makes no syscalls but the solver hand-off", "[daemon][rt]") {
  for (int controller : {1, 0}) {
    Rig r(controller);
    stickslip::testing::SyscallProbe probe;
    uint64_t allocs = 99;
    bool installed = false;
    std::thread t([&] {
      for (int k = 0; k < 20; ++k) {
        r.status(7.0, 1800);
        if (k % 5 == 0) r.driller(true, controller, 7.0);
        r.tick(100 * runtime::kNsPerMs);
      }
      installed = probe.install_on_this_thread();
      stickslip::testing::AllocProbe::arm();
      if (installed) probe.arm();
      // A generous budget: this test is about allocations and syscalls, not the scheduler
      // (a loaded machine or a sanitizer must not turn a late worker into a fallback).
      for (int k = 0; k < 200; ++k) {
        r.status(7.0 + 0.001 * k, 1800);
        if (k % 5 == 0) r.driller(true, controller, 7.0 + (k > 100 ? 1.0 : 0.0));
        r.tick(100 * runtime::kNsPerMs);
      }
      probe.disarm();
      stickslip::testing::AllocProbe::disarm();
      allocs = stickslip::testing::AllocProbe::count();
    });
    t.join();
    INFO("controller " << controller);
    CHECK(allocs == 0);
    CHECK(r.core->mode() == Mode::Active);
    CHECK(r.bus.bad_setpoints == 0);
    if (!installed) {
      WARN("syscall probe unavailable: " << probe.why());
      continue;
    }
    for (long nr : probe.seen()) {
      INFO("syscall " << stickslip::testing::SyscallProbe::name(nr) << " x" << probe.count(nr));
      CHECK((nr == SYS_futex || nr == SYS_clock_gettime));
    }
  }
}
