#pragma once
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/joint/joint_controller.hpp"
#include "firmware/joint/joint_loop.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"

namespace sim {

// A rotary joint of the ERM arm class (θ2/θ3): the default motor behind 111:1, 2000-count
// encoder, 24 V bridge.  Gains tuned on this plant (see tests/sim/joint).
fw::JointControllerConfig DefaultRotaryJointConfig();
DcMotorParams DefaultRotaryJointMotor();

// Joint loop + motor plant in lockstep: the scheduler runs the 10 kHz joint task, the plant
// advances one tick after each.  The target is commanded as a step at t = 0.
class JointStepExperiment {
 public:
  static constexpr uint32_t kLoopHz = 10000;
  static constexpr uint32_t kTraceDecimation = 100;  // one trace sample every 10 ms
  static constexpr uint32_t kTraceCapacity = 256;

  JointStepExperiment(const hal::CycleCounter* cycles, float step_units);

  // Runs `ticks` loop ticks.
  void Run(uint32_t ticks);

  // Results (joint units, measured by the firmware's own encoder position).
  float PeakPosition() const { return peak_; }
  float FinalPosition() const { return controller_.state().position; }
  float Target() const { return step_; }
  float TruePosition() const { return static_cast<float>(hw_.motor.JointPosition()); }
  float EncoderResolution() const { return fw::EncoderResolution(config_.encoder); }
  uint32_t TraceSize() const { return trace_size_; }
  float Trace(uint32_t i) const { return trace_[i]; }
  const fw::TaskStats& PidTaskStats() const { return scheduler_.Stats(0); }
  const fw::FaultLatch& faults() const { return faults_; }

 private:
  fw::JointControllerConfig config_;
  fw::FaultLatch faults_;
  fw::JointController controller_;
  SimJointHardware hw_;
  fw::JointLoop loop_;
  fw::Scheduler scheduler_;
  float step_;
  float peak_ = 0.0F;
  uint64_t ticks_ = 0;
  float trace_[kTraceCapacity] = {};
  uint32_t trace_size_ = 0;
};

}  // namespace sim
