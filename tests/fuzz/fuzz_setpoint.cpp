// Fuzz target: the setpoint invariant of stickslipd's tick (daemon::Core, issue 7). Whatever
// arrives on the bus and whatever the optimizer returns, every SpeedSetpoint the tick sends is
// finite, inside [omega_min, omega_max] and within the slew limit of the one before it (in an
// unbroken run of sent setpoints; the bus quantizes to 1e-3 rad/s).
//
// Input: a sequence of 12-byte records, one step each:
//   [0]      op: bits 0..2 what happens before the tick
//              0,1 TopDriveStatus (valid E2E, speed/torque from [2..5] scaled into range)
//              2   DrillerCommand (enable = [2] bit 0, controller = ([2] >> 1) % 5, target [3..4])
//              3   raw frame on a stickslipd id: id from [1], 8 bytes [2..9], len [10] % 9
//              4   solver answer: plan u[0..3] from [2..9] (16-bit, incl. NaN/inf/huge), status
//              5   solver answer: one garbage move (a double from [2..9] as is)
//              6,7 nothing
//            bit 3: the solver hangs past this tick's deadline
//            bits 4..5: time to the next tick, in extra periods (0 = on time)
//            bit 6: also the last TopDriveStatus again (next counter), bit 7: the last
//                   DrillerCommand again (keeps the plant and the panel fresh)
//   [1..11]  data as above
// The solver is a fake on the real DeadlineWorker thread: it returns what the input set.
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "fuzz_check.hpp"
#include "stickslip/control/baselines.hpp"
#include "stickslip/daemon/core.hpp"
#include "stickslip/proto/rig_messages.hpp"
#include "stickslip/runtime/clock.hpp"

using namespace stickslip;

namespace {

constexpr int64_t kPeriod = 20 * runtime::kNsPerMs;

class MemBus final : public daemon::Bus {
 public:
  bool recv(can_frame& f) noexcept override {
    if (head == n) return false;
    f = rx[head++ % rx.size()];
    return true;
  }
  void send(const can_frame& f) noexcept override {
    if ((f.can_id & CAN_SFF_MASK) != proto::SpeedSetpoint::kId) return;
    proto::SpeedSetpoint sp;
    FUZZ_CHECK(proto::decode(f, sp) == proto::DecodeResult::Ok, "a setpoint frame that does not decode");
    last = sp.speed;
    ++sent;
  }
  void push(const can_frame& f) noexcept {
    if (n - head < rx.size()) rx[n++ % rx.size()] = f;
  }
  std::array<can_frame, 64> rx{};
  std::size_t head = 0, n = 0;
  double last = 0;
  uint64_t sent = 0;
};

using daemon::supervisor::PlanStatus;
// A fuzzed status byte % 3: a failed solve or (twice as often) a good one.
constexpr PlanStatus kFuzzStatuses[] = {PlanStatus::Failed, PlanStatus::Ok, PlanStatus::Ok};

struct ScriptedAnswer {
  std::array<double, 4> u{};
  PlanStatus status = PlanStatus::Ok;
  bool set = false;
};

struct FuzzSolver final {
  using Job = daemon::SolveJob;
  using Answer = daemon::SolveAnswer;
  // The next answer, set by the harness while the worker may still be inside a late solve:
  // guarded by a mutex (a harness, not the control path).
  std::mutex m;
  ScriptedAnswer next;
  std::atomic<bool> hang{false};
  void set(const ScriptedAnswer& x) {
    std::lock_guard<std::mutex> g(m);
    next = x;
  }
  void solve(const daemon::SolveJob& j, daemon::SolveAnswer& a,
             const daemon::supervisor::SolveContext& ctx) noexcept {
    ScriptedAnswer now;
    {
      std::lock_guard<std::mutex> g(m);
      now = next;
    }
    a = daemon::SolveAnswer{};
    a.plan.length = 4;
    for (int i = 0; i < 4; ++i)
      a.plan.u[static_cast<std::size_t>(i)] = now.set ? now.u[static_cast<std::size_t>(i)] : j.target;
    a.plan.status = now.status;
    a.bit_speed = j.target;
    if (hang.load())
      while (runtime::now_ns() < ctx.deadline_ns + 2 * runtime::kNsPerMs)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
};

double u16_to(const uint8_t* p, double lo, double hi) {
  const double x = static_cast<double>(p[0] | (p[1] << 8)) / 65535.0;
  return lo + x * (hi - lo);
}
double wild(const uint8_t* p) {  // NaN, inf, huge, negative or ordinary
  const uint16_t r = static_cast<uint16_t>(p[0] | (p[1] << 8));
  switch (r % 8) {
    case 0: return std::nan("");
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return 1e300;
    case 4: return -static_cast<double>(r);
    default: return static_cast<double>(r) / 1000.0;  // 0 .. 65.5 rad/s
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 12 || size > 12 * 400) return 0;
  daemon::DaemonConfig cfg;
  cfg.settings.period = 0.02;
  cfg.omega_min = 0.0;
  cfg.limits.omega_max = 25.0;
  cfg.limits.slew = 10.0;
  cfg.controller = 0;  // the optimizer path (the fake solver) until the driller selects another
  cfg.target = 7.0;
  control::Limits lim;
  lim.omega_max = cfg.limits.omega_max;
  lim.slew = cfg.limits.slew;
  control::SoftSpeedConfig sc;
  sc.impedance = 339;
  sc.period = 1.8;
  control::SoftSpeed soft(0.02, lim, sc), fb(0.02, lim, sc);
  control::StiffPi stiff(0.02, lim);
  MemBus bus;
  auto solver = std::make_shared<FuzzSolver>();
  daemon::Core<FuzzSolver> core(cfg, 2900.0, bus,
                    std::array<control::Controller*, 5>{nullptr, &soft, nullptr, nullptr, &stiff}, fb,
                    solver);
  uint8_t c_status = 0, c_drill = 0;
  double last_speed = 7.0;
  proto::DrillerCommand last_drill{};
  bool have_drill = false;
  int64_t now = 1'000'000'000;
  double prev = std::nan("");
  for (std::size_t at = 0; at + 12 <= size; at += 12) {
    const uint8_t* r = data + at;
    const uint8_t op = r[0] & 7;
    can_frame f{};
    switch (op) {
      case 0:
      case 1: {
        proto::TopDriveStatus s;
        s.speed = u16_to(r + 2, -60, 60);
        s.motor_torque = u16_to(r + 4, -100000, 100000);
        s.status_word = static_cast<uint16_t>(r[6] & 31);
        last_speed = s.speed;
        if (proto::encode(s, c_status++, f) == proto::EncodeResult::Ok) bus.push(f);
        break;
      }
      case 2: {
        proto::DrillerCommand d;
        d.enable = r[2] & 1;
        d.mode_request = d.enable ? proto::ControllerMode::Active : proto::ControllerMode::Standby;
        d.controller_request = static_cast<proto::ControllerKind>((r[2] >> 1) % 5);
        d.target_bit_speed = u16_to(r + 3, 0, 50);
        last_drill = d;
        have_drill = true;
        if (proto::encode(d, c_drill++, f) == proto::EncodeResult::Ok) bus.push(f);
        break;
      }
      case 3: {
        static constexpr uint32_t ids[] = {proto::TopDriveStatus::kId, proto::DrillerCommand::kId,
                                           proto::PlantHeartbeat::kId, 0x7FF};
        f.can_id = ids[r[1] % 4];
        f.len = static_cast<uint8_t>(r[10] % 9);
        std::memcpy(f.data, r + 2, 8);
        bus.push(f);
        break;
      }
      case 4: {
        ScriptedAnswer x;
        x.set = true;
        for (int i = 0; i < 4; ++i) x.u[static_cast<std::size_t>(i)] = wild(r + 2 + 2 * i);
        x.status = kFuzzStatuses[r[10] % 3];
        solver->set(x);
        break;
      }
      case 5: {
        double v;
        std::memcpy(&v, r + 2, sizeof v);
        ScriptedAnswer x;
        x.set = true;
        x.u = {v, v, v, v};
        x.status = PlanStatus::Ok;
        solver->set(x);
        break;
      }
      default: break;
    }
    if (r[0] & 0x40) {
      proto::TopDriveStatus s;
      s.speed = last_speed;
      s.motor_torque = 1800;
      s.status_word = proto::TopDriveStatus::kStatusWordEnabled;
      if (proto::encode(s, c_status++, f) == proto::EncodeResult::Ok) bus.push(f);
    }
    if ((r[0] & 0x80) && have_drill && proto::encode(last_drill, c_drill++, f) == proto::EncodeResult::Ok)
      bus.push(f);
    solver->hang.store((r[0] & 8) != 0);
    const uint64_t before = bus.sent;
    core.tick(now, runtime::now_ns() + 3 * runtime::kNsPerMs, 0);
    if (bus.sent != before) {
      const double u = bus.last;
      FUZZ_CHECK(std::isfinite(u), "setpoint %g not finite", u);
      FUZZ_CHECK(u >= cfg.omega_min - 1e-9 && u <= cfg.limits.omega_max + 1e-9,
                 "setpoint %g outside [%g, %g]", u, cfg.omega_min, cfg.limits.omega_max);
      // Within the slew limit of the one sent on the tick before (the guard limits each step
      // to slew * period whatever the time between ticks).
      if (std::isfinite(prev))
        FUZZ_CHECK(std::abs(u - prev) <= cfg.limits.slew * 0.02 + 1.001e-3,
                   "setpoint %g after %g: more than the slew limit allows", u, prev);
      prev = u;
    } else {
      prev = std::nan("");
    }
    now += kPeriod * (1 + ((r[0] >> 4) & 3));
    fuzz_note("op %u: sent %llu, setpoint %g, mode %d\n", op,
              static_cast<unsigned long long>(bus.sent), bus.last, static_cast<int>(core.mode()));
  }
  solver->hang.store(false);
  return 0;
}
