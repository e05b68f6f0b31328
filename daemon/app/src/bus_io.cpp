#include "stickslip/daemon/bus_io.hpp"

#include "stickslip/proto/receiver.hpp"

namespace stickslip::daemon {

// The frames stickslipd consumes (proto's RxSet dispatches by id and counts every other id as
// unknown).
struct BusIo::Receivers
    : proto::RxSet<proto::TopDriveStatus, proto::DrillerCommand, proto::PlantHeartbeat> {
  using RxSet::RxSet;
};

BusIo::BusIo(Bus& bus, double window_s)
    : bus_(bus), window_ns_(static_cast<int64_t>(window_s * 1e9)),
      rx_(std::make_unique<Receivers>(stats_)) {}

BusIo::~BusIo() = default;

void BusIo::read_frames(int64_t now_ns) {
  if (!started_) {
    started_ = true;
    window_start_ = now_ns;
  }
  can_frame f;
  const auto now = static_cast<uint64_t>(now_ns);
  while (bus_.recv(f)) {
    const proto::RxResult r = rx_->on_frame(f, now);
    // The bad-frame window counts the frames meant for this node: all but standard frames of
    // ids it does not consume (error and extended frames count).
    const bool foreign =
        r == proto::RxResult::UnknownId && (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) == 0;
    if (!foreign) ++window_rx_;
  }
}

bool BusIo::bad_burst(int64_t now_ns) {
  const uint64_t rejected = stats_.rx_rejected() - stats_.unknown_ids;
  if (now_ns - window_start_ >= window_ns_) {
    const uint64_t bad = rejected - rejected_seen_;
    burst_ = window_rx_ >= 4 && 2 * bad > window_rx_;
    window_start_ = now_ns;
    window_rx_ = 0;
    rejected_seen_ = rejected;
  }
  return burst_;
}

bool BusIo::plant_fresh(int64_t now_ns) const {
  return rx_->get<proto::TopDriveStatus>().fresh(static_cast<uint64_t>(now_ns));
}

bool BusIo::driller_fresh(int64_t now_ns) const {
  return rx_->get<proto::DrillerCommand>().fresh(static_cast<uint64_t>(now_ns));
}

const proto::TopDriveStatus& BusIo::top_drive() const {
  return rx_->get<proto::TopDriveStatus>().latest();
}

const proto::DrillerCommand& BusIo::driller() const {
  return rx_->get<proto::DrillerCommand>().latest();
}

bool BusIo::send_setpoint(double speed, double& decoded) {
  proto::SpeedSetpoint sp;
  sp.speed = speed;
  can_frame f;
  if (proto::encode(sp, ctr_sp_++, f) != proto::EncodeResult::Ok) return false;
  bus_.send(f);
  proto::SpeedSetpoint back;
  proto::unpack(f, back);
  decoded = back.speed;
  return true;
}

void BusIo::send(const proto::ControllerStatus& m) {
  can_frame f;
  if (proto::encode(m, ctr_status_++, f) == proto::EncodeResult::Ok) bus_.send(f);
}

void BusIo::send(const proto::ControllerHeartbeat& m) {
  can_frame f;
  if (proto::encode(m, ctr_hb_++, f) == proto::EncodeResult::Ok) bus_.send(f);
}

void BusIo::send(const proto::SupervisorStatus& m) {
  can_frame f;
  if (proto::encode(m, ctr_sup_++, f) == proto::EncodeResult::Ok) bus_.send(f);
}

}  // namespace stickslip::daemon
