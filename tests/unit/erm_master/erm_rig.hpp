#pragma once
// The whole ERM on one in-process CAN bus, in lockstep at 100 us: the master under test, three
// real canopen::DriveNodes on the ERM plant's joints, the wrist encoder node fed by the plant's
// passive wrist, and a port for the test playing the host.
#include <cstdint>
#include <cstring>
#include <vector>

#include "firmware/apps/erm_master.hpp"
#include "firmware/canopen/drive_node.hpp"
#include "firmware/canopen/wrist_encoder_node.hpp"
#include "sim_board/can/in_process_bus.hpp"
#include "sim_board/erm/erm_plant.hpp"
#include "sim_board/erm_system/erm_system.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"

namespace erm_test {

constexpr uint64_t kTickUs = 100;

inline uint32_t FloatBits(float v) {
  uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

// The drive setup that matches the plant, exactly as the whole-ERM simulation builds it
// (encoder scaling in the drive's units, m for d1, rad for theta); the gains come through the
// master's extra SDO writes (MasterConfig).
inline canopen::DriveNodeConfig DriveConfig(const sim::ErmPlant& p, sim::ErmJoint j) {
  return sim::ErmSystem::DriveConfigFor(sim::ErmSystemConfig{}, p, j);
}

// The gain set verified on the plant (tests/sim/erm_plant), as the whole-ERM simulation
// writes it (sim::AddErmDefaultDriveGains).
inline erm_master::ErmMasterConfig MasterConfig() {
  erm_master::ErmMasterConfig c;
  sim::AddErmDefaultDriveGains(&c);
  return c;
}

struct Rig {
  explicit Rig(const erm_master::ErmMasterConfig& mc = MasterConfig(), bool with_wrist = true)
      : plant(sim::ErmPlantConfig{}),
        d1(DriveConfig(plant, sim::ErmJoint::kD1), &p_d1, &plant.Joint(sim::ErmJoint::kD1).encoder,
           &plant.Joint(sim::ErmJoint::kD1).pwm, &plant.Joint(sim::ErmJoint::kD1).brake),
        t2(DriveConfig(plant, sim::ErmJoint::kTheta2), &p_t2, &plant.Joint(sim::ErmJoint::kTheta2).encoder,
           &plant.Joint(sim::ErmJoint::kTheta2).pwm, &plant.Joint(sim::ErmJoint::kTheta2).brake),
        t3(DriveConfig(plant, sim::ErmJoint::kTheta3), &p_t3, &plant.Joint(sim::ErmJoint::kTheta3).encoder,
           &plant.Joint(sim::ErmJoint::kTheta3).pwm, &plant.Joint(sim::ErmJoint::kTheta3).brake),
        wrist(5, &p_wrist),
        master(mc, &p_master, &estop),
        wrist_present(with_wrist) {
    bus.Attach(&p_master);
    bus.Attach(&p_d1);
    bus.Attach(&p_t2);
    bus.Attach(&p_t3);
    if (with_wrist) bus.Attach(&p_wrist);
    bus.Attach(&p_host);
    FeedWrist();
    master.Boot(now);
    d1.Boot(now);
    t2.Boot(now);
    t3.Boot(now);
    if (with_wrist) wrist.Boot(now);
  }

  void FeedWrist() {
    wrist.SetAngles(static_cast<float>(plant.WristEncoderAngle(sim::ErmWristJoint::kTheta4)),
                    static_cast<float>(plant.WristEncoderAngle(sim::ErmWristJoint::kTheta5)));
  }

  void Ticks(int n) {
    for (int i = 0; i < n; ++i) {
      now += kTickUs;
      master.Step(now);
      if (run_d1) d1.Step(now);
      if (run_t2) t2.Step(now);
      if (run_t3) t3.Step(now);
      if (wrist_present) wrist.Step(now);
      plant.Step(1e-4);
      FeedWrist();
      hal::CanFrame f;
      while (p_host.Receive(&f)) {
        if (record_host) host_rx.push_back(f);
      }
    }
  }
  void Seconds(double s) { Ticks(static_cast<int>(s * 1e4 + 0.5)); }

  // Runs until the master is in `s` (true) or `max_s` passed (false).
  bool RunUntil(erm_master::MasterState s, double max_s) {
    const int limit = static_cast<int>(max_s * 1e4);
    for (int i = 0; i < limit; ++i) {
      if (master.state() == s) return true;
      Ticks(1);
    }
    return master.state() == s;
  }

  void Host(const erm_master::HostCommand& c) { p_host.Send(erm_master::EncodeHostCommand(1, c)); }
  void HostRaw(const hal::CanFrame& f) { p_host.Send(f); }

  // Last telemetry frames the host received.
  bool LastPose(erm_master::TelemetryPose* t) const {
    for (auto it = host_rx.rbegin(); it != host_rx.rend(); ++it) {
      if (erm_master::DecodeTelemetryPose(*it, 1, t) == erm_master::TelemetryDecode::kOk) return true;
    }
    return false;
  }
  bool LastStatus(erm_master::TelemetryStatus* t) const {
    for (auto it = host_rx.rbegin(); it != host_rx.rend(); ++it) {
      if (erm_master::DecodeTelemetryStatus(*it, 1, t) == erm_master::TelemetryDecode::kOk) return true;
    }
    return false;
  }

  double Joint(sim::ErmJoint j) const { return plant.JointPosition(j); }

  uint64_t now = 0;
  sim::InProcessCanBus bus;
  sim::InProcessCanPort<128> p_master, p_d1, p_t2, p_t3, p_wrist, p_host;
  sim::SimDigitalInput estop;
  sim::ErmPlant plant;
  canopen::DriveNode d1, t2, t3;
  canopen::WristEncoderNode wrist;
  erm_master::ErmMasterNode master;
  bool wrist_present;
  bool run_d1 = true, run_t2 = true, run_t3 = true;
  bool record_host = true;  // false: no std::vector growth (the heap test)
  std::vector<hal::CanFrame> host_rx;
};

}  // namespace erm_test
