#pragma once
#include <cstdint>

#include "hal/clock.hpp"
#include "hal/digital_io.hpp"
#include "hal/encoder.hpp"
#include "hal/pwm.hpp"
#include "sim_board/plant/dc_motor.hpp"

namespace sim {

// Simulated time that advances only when the plant is stepped: every run is deterministic
// and can go faster (or slower) than real time.
class LockstepClock final : public hal::Clock {
 public:
  uint64_t NowMicros() const override { return now_us_; }
  void Advance(uint64_t us) { now_us_ += us; }

 private:
  uint64_t now_us_ = 0;
};

// Encoder whose counter is the plant motor's, with fault injection for tests.  Like a
// hardware counter register, the count is latched when the plant moves (Latch()), so reading
// it costs the firmware what a register read costs, not the plant's arithmetic.
class SimEncoder final : public hal::Encoder {
 public:
  explicit SimEncoder(const DcMotor* motor) : motor_(motor) { Latch(); }
  uint32_t RawCount() const override;
  void Latch() { latched_ = motor_->EncoderRaw(); }
  uint8_t CounterBits() const override { return motor_->params().encoder_bits; }
  bool SignalFault() const override { return signal_fault_; }

  void InjectSignalFault(bool on) { signal_fault_ = on; }
  // Adds a constant offset to what the counter shows (a glitch: lost or extra counts).
  void InjectCountGlitch(int32_t counts) { glitch_ += counts; }

 private:
  const DcMotor* motor_;
  uint32_t latched_ = 0;
  bool signal_fault_ = false;
  int32_t glitch_ = 0;
};

// PWM channel that remembers the duty for the plant, with a gate-driver fault input.
class SimPwm final : public hal::PwmChannel {
 public:
  void SetDuty(float duty) override { duty_ = duty; }
  void Enable(bool on) override { enabled_ = on; }
  bool Enabled() const override { return enabled_; }
  bool DriverFault() const override { return driver_fault_; }

  float duty() const { return duty_; }
  void InjectDriverFault(bool on) { driver_fault_ = on; }

 private:
  float duty_ = 0.0F;
  bool enabled_ = false;
  bool driver_fault_ = false;
};

class SimDigitalOutput final : public hal::DigitalOutput {
 public:
  explicit SimDigitalOutput(bool initial = true) : value_(initial) {}
  void Set(bool active) override { value_ = active; }
  bool Get() const override { return value_; }

 private:
  bool value_;
};

class SimDigitalInput final : public hal::DigitalInput {
 public:
  bool Read() const override { return value_; }
  void Drive(bool v) { value_ = v; }

 private:
  bool value_ = false;
};

// The e-stop chain of a robot: one normally-closed loop through an e-stop button at every
// station (IEC 60204-1: the chain is opened, never closed, by a stop request; a cut wire reads
// as pressed), read by every node at its own input (pull-up, open = true = stop).  Pressing
// any button opens the loop for every node at once; a broken tap (the wire into one node's
// input cut) opens it for that node only, the case that leaves the others to the bus.
class SimEstopChain {
 public:
  static constexpr int kMaxStations = 8;

  class Tap final : public hal::DigitalInput {
   public:
    bool Read() const override { return chain_->LoopOpen() || cut_; }

   private:
    friend class SimEstopChain;
    const SimEstopChain* chain_ = nullptr;
    bool cut_ = false;
  };

  SimEstopChain() {
    for (Tap& t : taps_) t.chain_ = this;
  }
  SimEstopChain(const SimEstopChain&) = delete;
  SimEstopChain& operator=(const SimEstopChain&) = delete;

  // Station i's button (i outside 0..kMaxStations-1 is ignored).
  void Press(int station, bool pressed) {
    if (station >= 0 && station < kMaxStations) pressed_[station] = pressed;
  }
  // Station i's input wire cut (only that node reads open).
  void CutTap(int station, bool cut) {
    if (station >= 0 && station < kMaxStations) taps_[station].cut_ = cut;
  }
  // Station 0's button: the one the operator has (drives the whole loop).
  void Drive(bool pressed) { Press(0, pressed); }
  void CloseAll() {
    for (int i = 0; i < kMaxStations; ++i) {
      pressed_[i] = false;
      taps_[i].cut_ = false;
    }
  }
  bool LoopOpen() const {
    for (bool p : pressed_) {
      if (p) return true;
    }
    return false;
  }
  const Tap* tap(int station) const { return &taps_[station < 0 || station >= kMaxStations ? 0 : station]; }

 private:
  bool pressed_[kMaxStations] = {};
  Tap taps_[kMaxStations];
};

// A cycle counter driven by the simulation itself, for deterministic task statistics on the
// host: each Advance() is what the test or runner chooses to charge.
class SimCycleCounter final : public hal::CycleCounter {
 public:
  uint32_t Cycles() const override { return cycles_; }
  uint32_t CyclesPerSecond() const override { return 168000000u; }
  void Advance(uint32_t c) { cycles_ += c; }

 private:
  uint32_t cycles_ = 0;
};

// One motor's hardware as the firmware sees it: encoder, PWM, brake, wired to the plant.
struct SimJointHardware {
  explicit SimJointHardware(const DcMotorParams& p) : motor(p), encoder(&motor) {}
  // Advances the plant by dt with the present PWM/brake outputs.
  void StepPlant(double dt) {
    motor.Step(pwm.duty(), pwm.Enabled(), brake.Get(), dt);
    encoder.Latch();
  }

  DcMotor motor;
  SimEncoder encoder;
  SimPwm pwm;
  SimDigitalOutput brake{true};
};

}  // namespace sim
