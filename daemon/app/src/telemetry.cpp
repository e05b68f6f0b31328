#include "stickslip/daemon/telemetry.hpp"

#include <cmath>
#include <ctime>

#include "stickslip/common/error.hpp"
#include "stickslip/rig/scenario.hpp"
#include "stickslip/daemon/supervisor/state_machine.hpp"

namespace stickslip::daemon {

TelemetryWriter::TelemetryWriter(CoreBase& core, const std::string& path, bool monotonic_clock)
    : core_(core), monotonic_clock_(monotonic_clock) {
  timespec rt{}, mt{};
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mt);
  unix_offset_s_ = static_cast<double>(rt.tv_sec - mt.tv_sec) + 1e-9 * static_cast<double>(rt.tv_nsec - mt.tv_nsec);
  if (path.empty()) return;
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw InputError(path, "cannot open the telemetry file for writing");
  std::fprintf(f_, "%s\n", kTelemetryHeader);
}

TelemetryWriter::~TelemetryWriter() {
  stop();
  if (f_) std::fclose(f_);
}

void TelemetryWriter::start() { th_.start([this] { drain(); }, std::chrono::milliseconds(20)); }
void TelemetryWriter::stop() {
  th_.stop();
  drain();
}

void TelemetryWriter::drain() {
  EventRecord e;
  while (core_.events().try_pop(e)) {
    std::fprintf(stderr, "stickslipd: t=%.3f s %s -> %s (%s)\n", e.t,
                 supervisor::to_string(static_cast<supervisor::Mode>(e.from)),
                 supervisor::to_string(static_cast<supervisor::Mode>(e.to)),
                 supervisor::to_string(static_cast<supervisor::Reason>(e.reason)));
  }
  TelemetryRow r;
  while (core_.telemetry().try_pop(r)) {
    ++rows_;
    if (!f_) continue;
    std::fprintf(f_,
                 "%.4f,%llu,%.1f,%.1f,%.1f,%.6g,%.6g,%.6g,%.6g,%.4g,%.6g,%llu,%u,%s,%s,%s,%u,%.6f,"
                 "%llu,%llu,%llu,%llu,%llu,%llu,%llu\n",
                 r.t, static_cast<unsigned long long>(r.tick),
                 static_cast<double>(r.lateness_ns) / 1e3, static_cast<double>(r.solve_ns) / 1e3,
                 static_cast<double>(r.latency_ns) / 1e3, r.top_drive_speed, r.motor_torque,
                 r.torque, r.bit_estimate, r.target, r.setpoint,
                 static_cast<unsigned long long>(r.misses), unsigned{r.status_word},
                 supervisor::to_string(static_cast<supervisor::Mode>(r.mode)),
                 rig::controller_name(r.controller),
                 supervisor::to_string(static_cast<supervisor::Source>(r.source)), unsigned{r.sent},
                 monotonic_clock_ ? 1e-9 * static_cast<double>(r.clock_ns) + unix_offset_s_
                                  : std::nan(""),
                 static_cast<unsigned long long>(r.bus[0]), static_cast<unsigned long long>(r.bus[1]),
                 static_cast<unsigned long long>(r.bus[2]), static_cast<unsigned long long>(r.bus[3]),
                 static_cast<unsigned long long>(r.bus[4]), static_cast<unsigned long long>(r.bus[5]),
                 static_cast<unsigned long long>(r.bus[6]));
  }
  if (f_) std::fflush(f_);
}

}  // namespace stickslip::daemon
