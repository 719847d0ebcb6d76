// The STM32F4 node images' ERM settings (board/stm32f4/erm_node_config.hpp) are the ones the
// whole-ERM simulation runs with (sim_board/erm_system), so what is flashed is what the
// closed-loop and PIL tests verified.
#include <cstring>

#include "CppUTest/TestHarness.h"
#include "board/stm32f4/erm_node_config.hpp"
#include "sim_board/erm_system/erm_system.hpp"

TEST_GROUP(ErmNodeConfig){};

TEST(ErmNodeConfig, DriveHardwareMatchesTheSimulatedDrives) {
  sim::ErmSystemConfig sc;
  sim::ErmPlant plant(sc.plant);
  for (int j = 0; j < 3; ++j) {
    const canopen::DriveNodeConfig s = sim::ErmSystem::DriveConfigFor(sc, plant, static_cast<sim::ErmJoint>(j));
    const canopen::DriveNodeConfig b = board::ErmDriveNodeConfig(sim::kErmDriveIds[j]);
    LONGS_EQUAL(s.node_id, b.node_id);
    CHECK_TRUE(s.hw.loop_hz == b.hw.loop_hz);
    LONGS_EQUAL(s.hw.encoder.counts_per_motor_rev, b.hw.encoder.counts_per_motor_rev);
    CHECK_TRUE(s.hw.encoder.gear_ratio == b.hw.encoder.gear_ratio);
    CHECK_TRUE(s.hw.encoder.units_per_output_rev == b.hw.encoder.units_per_output_rev);
    LONGS_EQUAL(s.hw.encoder.max_delta_counts, b.hw.encoder.max_delta_counts);
    CHECK_TRUE(s.hw.hard_limit_margin == b.hw.hard_limit_margin);
    CHECK_TRUE(s.hw.d_cutoff_hz == b.hw.d_cutoff_hz);
    CHECK_TRUE(s.hw.integral_limit == b.hw.integral_limit);
    CHECK_TRUE(s.hw.travel_min == b.hw.travel_min);
    CHECK_TRUE(s.hw.travel_max == b.hw.travel_max);
    // The simulation's offset places the plant's start pose; the image has no homing (0).
    LONGS_EQUAL(0, b.hw.encoder.offset_counts);
  }
}

TEST(ErmNodeConfig, MasterWritesTheSimulatedGains) {
  const erm_master::ErmMasterConfig s = sim::ErmSystem::MasterConfigFor(sim::ErmSystemConfig{});
  erm_master::ErmMasterConfig b;
  board::AddErmDriveGains(&b);
  for (int i = 0; i < erm_master::kDriveCount; ++i) {
    LONGS_EQUAL(s.drives[i].node_id, b.drives[i].node_id);
    LONGS_EQUAL(s.drives[i].extra_count, b.drives[i].extra_count);
    for (int k = 0; k < s.drives[i].extra_count; ++k) {
      LONGS_EQUAL(s.drives[i].extra[k].index, b.drives[i].extra[k].index);
      LONGS_EQUAL(s.drives[i].extra[k].sub, b.drives[i].extra[k].sub);
      LONGS_EQUAL(s.drives[i].extra[k].size, b.drives[i].extra[k].size);
      LONGS_EQUAL(s.drives[i].extra[k].value, b.drives[i].extra[k].value);
    }
  }
  LONGS_EQUAL(s.node_id, b.node_id);
  LONGS_EQUAL(s.wrist_id, b.wrist_id);
  LONGS_EQUAL(s.sync_period_us, b.sync_period_us);
}
