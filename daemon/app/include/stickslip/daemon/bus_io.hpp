#pragma once
// stickslipd's hardware interface (ros2_control's split of a controller manager's cycle): the
// frames the tick consumes, each through its E2E receiver, the bad-frame window, and the frames
// it sends with their rolling counters. Nothing here decides anything: the supervision and the
// controller manager read what it received, the tick tells it what to send.
#include <linux/can.h>

#include <cstdint>
#include <memory>

#include "stickslip/proto/bus_stats.hpp"
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::daemon {

// The bus as the tick sees it. recv: non-blocking, false when nothing is pending.
class Bus {
 public:
  virtual ~Bus() = default;
  virtual bool recv(can_frame& f) noexcept = 0;
  virtual void send(const can_frame& f) noexcept = 0;
  virtual void flush() noexcept {}
  // From the arrival of the last TopDriveStatus to the last SpeedSetpoint sent (0 if unknown).
  virtual int64_t setpoint_latency_ns() const noexcept { return 0; }
  // The newest TopDriveStatus's age now, from its receive time (0 if unknown, and in lockstep,
  // where the plant waits for the tick).
  virtual int64_t status_age_ns() const noexcept { return 0; }
};

class BusIo {
 public:
  // window_s: the bad-frame window [s] (a burst: at least 4 frames for this node in a window,
  // more than half of them rejected).
  BusIo(Bus& bus, double window_s);
  ~BusIo();
  BusIo(const BusIo&) = delete;
  BusIo& operator=(const BusIo&) = delete;

  // Every pending frame into its receiver; the first call starts the bad-frame window.
  void read_frames(int64_t now_ns);
  // The bad-frame window's verdict, judged once a window (the last verdict in between).
  bool bad_burst(int64_t now_ns);

  bool plant_fresh(int64_t now_ns) const;
  bool driller_fresh(int64_t now_ns) const;
  const proto::TopDriveStatus& top_drive() const;
  const proto::DrillerCommand& driller() const;

  // Sends the setpoint; true with the speed the drive decodes from the frame.
  bool send_setpoint(double speed, double& decoded);
  void send(const proto::ControllerStatus& m);
  void send(const proto::ControllerHeartbeat& m);
  void send(const proto::SupervisorStatus& m);
  void flush() { bus_.flush(); }

  int64_t status_age_ns() const { return bus_.status_age_ns(); }
  int64_t setpoint_latency_ns() const { return bus_.setpoint_latency_ns(); }
  proto::BusStats& stats() { return stats_; }
  const proto::BusStats& stats() const { return stats_; }

 private:
  struct Receivers;
  Bus& bus_;
  int64_t window_ns_;
  proto::BusStats stats_;
  std::unique_ptr<Receivers> rx_;
  bool started_ = false;
  int64_t window_start_ = 0;
  uint64_t window_rx_ = 0, rejected_seen_ = 0;
  bool burst_ = false;
  uint8_t ctr_sp_ = 0, ctr_status_ = 0, ctr_hb_ = 0, ctr_sup_ = 0;
};

}  // namespace stickslip::daemon
