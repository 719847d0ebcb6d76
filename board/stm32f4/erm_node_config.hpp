#pragma once
// The ERM's per-node settings the two STM32F4 node images need beyond the firmware defaults:
// the joint drives' hardware facts (encoder, gear, lead, limits margin) and the PID gains the
// master writes to them at configuration.  Header-only and board-independent so the host
// test (tests/target/erm/test_erm_node_config.cpp) checks them against the whole-ERM
// simulation's (sim_board/erm_system: DriveConfigFor, ErmDefaultDriveGains), which were
// verified on the plant.
#include <cstdint>

#include "firmware/apps/erm_master.hpp"
#include "firmware/canopen/drive_node.hpp"

namespace board {

constexpr uint32_t kErmNodeTickHz = 10000;  // drive loop and master step rate

// Drive node ids: 2 d1 (lead screw, metres), 3 theta2, 4 theta3 (rad).  The encoder count at
// power-on is the joint's zero (no homing in the image: offset 0).
inline canopen::DriveNodeConfig ErmDriveNodeConfig(uint8_t id) {
  canopen::DriveNodeConfig c;
  c.node_id = id;
  c.serial = id;
  c.hw.loop_hz = static_cast<float>(kErmNodeTickHz);
  c.hw.encoder.counts_per_motor_rev = 2000;
  c.hw.encoder.gear_ratio = 111.0F;
  c.hw.encoder.max_delta_counts = 150;  // 1060 rad/s at 10 kHz is 34 counts a tick
  c.hw.integral_limit = 0.2F;
  if (id == 2) {
    c.hw.encoder.units_per_output_rev = 20.0F * 1e-3F;  // 20 mm lead, in m
    c.hw.hard_limit_margin = 0.005F;
  } else {
    c.hw.encoder.units_per_output_rev = 6.2831853F;
    c.hw.hard_limit_margin = 0.05F;
    c.hw.d_cutoff_hz = 100.0F;
  }
  // 0x607D writes stay inside the joint range the master configures (plus the margin).
  erm_master::DriveJointRange(erm::ErmRobot{}, id - 2, &c.hw.travel_min, &c.hw.travel_max);
  c.hw.travel_min -= c.hw.hard_limit_margin;
  c.hw.travel_max += c.hw.hard_limit_margin;
  return c;
}

// PID gains (0x2000/1..4) appended to each drive's extra SDO writes, in the drives' units.
inline void AddErmDriveGains(erm_master::ErmMasterConfig* c) {
  // d1 (m): 3 duty/mm, 30 duty/(mm s), feed-forward full duty at 30.7 mm/s.  theta (rad): full
  // duty at 9.65 rad/s, kff carrying kd (the D term acts on the measured rate).
  constexpr float kGains[2][4] = {{3000.0F, 30000.0F, 0.0F, 1000.0F / 30.7F},   // d1
                                  {60.0F, 600.0F, 1.5F, 1.0F / 9.65F + 1.5F}};  // theta2, theta3
  for (int i = 0; i < erm_master::kDriveCount; ++i) {
    const float* g = kGains[i == erm_master::kDriveD1 ? 0 : 1];
    erm_master::AddDriveGains(&c->drives[i], g[0], g[1], g[2], g[3]);
  }
}

}  // namespace board
