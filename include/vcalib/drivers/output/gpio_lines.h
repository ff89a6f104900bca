// GPIO outputs through libgpiod 1.6: status lines ("calibrated", "drift alarm") and a camera
// trigger.
#pragma once

#include <cstdint>
#include <string>

struct gpiod_chip;
struct gpiod_line;

namespace vcalib {

/// One output line, as configured.
struct GpioLineConfig {
  /// The chip: "gpiochip0", "/dev/gpiochip0", "0" or the chip label (gpiod_chip_open_lookup).
  std::string chip;
  std::string line_name;    ///< line name within the chip (wins over line_offset when not empty)
  int line_offset = -1;     ///< line offset within the chip, used when line_name is empty
  bool active_low = false;  ///< the line is electrically low when "active"
  std::string consumer = "vcalibd";  ///< consumer label shown by gpioinfo
  /// A line is used when chip is set; an unused line is valid and does nothing.
  bool enabled() const { return !chip.empty(); }
  /// Checks the fields (not the hardware); *why names the field.
  bool isValid(std::string* why) const;
  /// "gpiochip0 line 'CAL_OK'" or "gpiochip0 line 5", for messages.
  std::string describe() const;
};

/// One requested output line. Not copyable. Log prefix "gpio <role>:".
class GpioOutputLine {
 public:
  enum class State { kClosed, kOpen };

  /// role names the line in messages, e.g. "calibrated", "drift_alarm", "trigger".
  GpioOutputLine(GpioLineConfig config, std::string role);
  ~GpioOutputLine();
  GpioOutputLine(const GpioOutputLine&) = delete;
  GpioOutputLine& operator=(const GpioOutputLine&) = delete;

  /// Opens the chip and requests the line as an output at logical value initial_active.
  /// 0 on success, -errno on failure with *why naming the role, chip and line (a missing chip or
  /// line is a configuration error: -ENOENT).
  int open(bool initial_active, std::string* why);
  void close();
  /// Sets the logical value (active = asserted, whatever active_low says). 0 or -errno.
  int set(bool active);
  State state() const { return state_; }
  /// Last logical value set (false when closed).
  bool active() const { return active_; }
  const GpioLineConfig& config() const { return config_; }

 private:
  GpioLineConfig config_;
  std::string role_;
  std::string log_prefix_;
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
  State state_ = State::kClosed;
  bool active_ = false;
  bool set_failed_ = false;
};

/// Square-wave schedule of a trigger: the line is active for the first width_ns of every
/// period_ns, periods starting at phase_ns. Pure, so it is tested without hardware.
struct PulseSchedule {
  int64_t period_ns = 0;
  int64_t width_ns = 0;
  int64_t phase_ns = 0;
  /// Logical level at t_ns.
  bool levelAt(int64_t t_ns) const;
  /// The first edge (rising or falling) strictly after t_ns.
  int64_t nextEdgeNs(int64_t t_ns) const;
};

/// Pulses a line at the frame rate for hardware-triggered cameras.
///
/// Drivers own no threads (the daemon does), so the trigger is driven from outside: the daemon
/// calls tick(now_ns) from a thread that sleeps until nextEdgeNs() (clock_nanosleep,
/// CLOCK_MONOTONIC, ideally SCHED_FIFO); tick() sets the line when its level must change.
/// Late ticks shorten a pulse but never shift the period grid (no drift).
class CameraTrigger {
 public:
  struct Options {
    double fps = 30.0;               ///< trigger rate, Hz
    double pulse_width_us = 1000.0;  ///< active time per pulse, µs (less than a period)
    bool isValid(std::string* why) const;
  };

  CameraTrigger(GpioLineConfig line, Options options);
  /// Opens the line (inactive) and starts the period grid at start_ns. 0 or -errno (+ *why).
  int open(int64_t start_ns, std::string* why);
  void close();
  /// Brings the line to the level the schedule has at now_ns. 0 or -errno.
  int tick(int64_t now_ns);
  /// When the daemon should call tick() next.
  int64_t nextEdgeNs(int64_t now_ns) const { return schedule_.nextEdgeNs(now_ns); }
  /// Rising edges produced so far.
  int64_t pulses() const { return pulses_; }
  const PulseSchedule& schedule() const { return schedule_; }

 private:
  GpioOutputLine line_;
  Options options_;
  PulseSchedule schedule_;
  int64_t pulses_ = 0;
};

}  // namespace vcalib
