// GPIO outputs through libgpiod 1.6: status lines ("calibrated", "drift alarm") and a camera
// trigger.
#include "vcalib/drivers/output/gpio_lines.h"

#include <gpiod.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "vcalib/drivers/log.h"

namespace vcalib {

bool GpioLineConfig::isValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (!enabled()) return true;
  if (line_name.empty() && line_offset < 0)
    return fail("gpio " + chip + ": set 'line' to a line name or a non-negative offset");
  if (consumer.empty()) return fail("gpio " + describe() + ": 'consumer' must not be empty");
  return true;
}

std::string GpioLineConfig::describe() const {
  if (!line_name.empty()) return chip + " line '" + line_name + "'";
  return chip + " line " + std::to_string(line_offset);
}

GpioOutputLine::GpioOutputLine(GpioLineConfig config, std::string role)
    : config_(std::move(config)), role_(std::move(role)), log_prefix_("gpio " + role_) {}

GpioOutputLine::~GpioOutputLine() {
  close();
}

int GpioOutputLine::open(bool initial_active, std::string* why) {
  close();
  auto fail = [&](int err, const std::string& msg) {
    if (why) *why = "gpio " + role_ + ": " + msg;
    close();
    return -err;
  };
  std::string invalid;
  if (!config_.isValid(&invalid)) return fail(EINVAL, invalid);
  if (!config_.enabled()) return fail(EINVAL, "no chip configured");

  chip_ = gpiod_chip_open_lookup(config_.chip.c_str());
  if (!chip_) {
    const int err = errno ? errno : ENOENT;
    return fail(err, "cannot open GPIO chip '" + config_.chip + "' (for " + config_.describe() +
                         "): " + std::strerror(err) +
                         (err == ENOENT ? " (no such chip; list chips with gpiodetect)" : ""));
  }
  const unsigned num_lines = gpiod_chip_num_lines(chip_);
  if (!config_.line_name.empty()) {
    line_ = gpiod_chip_find_line(chip_, config_.line_name.c_str());
    if (!line_)
      return fail(ENOENT, "chip '" + config_.chip + "' has no line named '" + config_.line_name +
                              "' (list lines with gpioinfo " + config_.chip + ")");
  } else {
    if (static_cast<unsigned>(config_.line_offset) >= num_lines)
      return fail(ENOENT, "chip '" + config_.chip + "' has " + std::to_string(num_lines) +
                              " lines: offset " + std::to_string(config_.line_offset) +
                              " does not exist");
    line_ = gpiod_chip_get_line(chip_, static_cast<unsigned>(config_.line_offset));
    if (!line_) {
      const int err = errno ? errno : EIO;
      return fail(err, "cannot get " + config_.describe() + ": " + std::strerror(err));
    }
  }
  const int flags = config_.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request_output_flags(line_, config_.consumer.c_str(), flags,
                                      initial_active ? 1 : 0) != 0) {
    const int err = errno ? errno : EIO;
    const char* user = gpiod_line_consumer(line_);
    return fail(err, "cannot request " + config_.describe() + " as output: " + std::strerror(err) +
                         (user ? std::string(" (used by '") + user + "')" : std::string()));
  }
  state_ = State::kOpen;
  active_ = initial_active;
  set_failed_ = false;
  VCALIB_LOG_INFO(log_prefix_, "%s requested as output%s, consumer '%s'",
                  config_.describe().c_str(), config_.active_low ? " (active low)" : "",
                  config_.consumer.c_str());
  return 0;
}

void GpioOutputLine::close() {
  if (line_ && state_ == State::kOpen) gpiod_line_release(line_);
  line_ = nullptr;
  if (chip_) gpiod_chip_close(chip_);
  chip_ = nullptr;
  state_ = State::kClosed;
  active_ = false;
}

int GpioOutputLine::set(bool active) {
  if (state_ != State::kOpen) return -ENOTCONN;
  if (gpiod_line_set_value(line_, active ? 1 : 0) != 0) {
    const int err = errno ? errno : EIO;
    if (!set_failed_)
      VCALIB_LOG_ERROR(log_prefix_, "setting %s failed: %s", config_.describe().c_str(),
                       std::strerror(err));
    set_failed_ = true;
    return -err;
  }
  set_failed_ = false;
  active_ = active;
  return 0;
}

bool PulseSchedule::levelAt(int64_t t_ns) const {
  if (period_ns <= 0 || t_ns < phase_ns) return false;
  return (t_ns - phase_ns) % period_ns < width_ns;
}

int64_t PulseSchedule::nextEdgeNs(int64_t t_ns) const {
  if (period_ns <= 0) return INT64_MAX;
  if (t_ns < phase_ns) return phase_ns;
  const int64_t start = phase_ns + (t_ns - phase_ns) / period_ns * period_ns;
  if (t_ns < start + width_ns) return start + width_ns;
  return start + period_ns;
}

bool CameraTrigger::Options::isValid(std::string* why) const {
  if (!(fps > 0.0 && fps <= 1000.0)) {
    if (why) *why = "trigger: 'fps' must be in (0, 1000], got " + std::to_string(fps);
    return false;
  }
  const double period_us = 1e6 / fps;
  if (!(pulse_width_us > 0.0 && pulse_width_us < period_us)) {
    if (why)
      *why = "trigger: 'pulse_width_us' must be in (0, " + std::to_string(period_us) + ") at " +
             std::to_string(fps) + " fps, got " + std::to_string(pulse_width_us);
    return false;
  }
  return true;
}

CameraTrigger::CameraTrigger(GpioLineConfig line, Options options)
    : line_(std::move(line), "trigger"), options_(options) {}

int CameraTrigger::open(int64_t start_ns, std::string* why) {
  if (!options_.isValid(why)) return -EINVAL;
  schedule_.period_ns = std::llround(1e9 / options_.fps);
  schedule_.width_ns = std::llround(options_.pulse_width_us * 1e3);
  schedule_.phase_ns = start_ns;
  pulses_ = 0;
  return line_.open(false, why);
}

void CameraTrigger::close() {
  line_.close();
}

int CameraTrigger::tick(int64_t now_ns) {
  const bool level = schedule_.levelAt(now_ns);
  if (level == line_.active() && line_.state() == GpioOutputLine::State::kOpen) return 0;
  const int rc = line_.set(level);
  if (rc == 0 && level) ++pulses_;
  return rc;
}

}  // namespace vcalib
