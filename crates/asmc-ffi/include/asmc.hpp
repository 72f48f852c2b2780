// asmc: a header-only C++17 wrapper over the C ABI (asmc.h) for driver
// authors: RAII handles, std::array in and out, asmc::Error (a
// std::runtime_error with the status code) for every failed call.
//
// Make and configure everything outside the control loop (those calls
// allocate and may throw); in it, Driver::tick neither allocates nor
// throws on a valid reading. A NaN in a reading is not thrown: the tick
// runs, stops the arm, and says so (Tick::status, Driver::stop_reason()).
//
//   asmc::Chain chain("sawyer.urdf", "right_arm_base_link", "tool_tip");
//   asmc::Config config(ASMC_CONTROLLER_KIND_ASMC, "sawyer", 7);
//   config.set("targets.fz_ref", -10.0);
//   asmc::Controller controller(chain, config);
//   asmc::Driver driver(controller, asmc::limits(7, 8.0));
//   AsmcTick tick = driver.tick(reading);   // in the loop
#ifndef ASMC_HPP
#define ASMC_HPP

#include <array>
#include <cstddef>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "asmc.h"

namespace asmc {

/// A failed call: its status code and the library's message.
class Error : public std::runtime_error {
 public:
  Error(AsmcStatus status, const std::string &what) : std::runtime_error(what), status_(status) {}
  AsmcStatus status() const noexcept { return status_; }

 private:
  AsmcStatus status_;
};

/// Throws asmc::Error unless `s` is ASMC_STATUS_OK.
inline void check(AsmcStatus s, const char *call) {
  if (s != ASMC_STATUS_OK) throw Error(s, std::string(call) + ": " + asmc_last_error());
}

namespace detail {
/// A handle owned by one object (movable, not copyable).
template <typename T, void (*Free)(T *)>
class Owned {
 public:
  Owned() = default;
  explicit Owned(T *p) : p_(p) {}
  Owned(Owned &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
  Owned &operator=(Owned &&o) noexcept {
    if (this != &o) {
      Free(p_);
      p_ = std::exchange(o.p_, nullptr);
    }
    return *this;
  }
  Owned(const Owned &) = delete;
  Owned &operator=(const Owned &) = delete;
  ~Owned() { Free(p_); }
  /// The C handle, for the C functions.
  T *handle() const noexcept { return p_; }

 protected:
  T *p_ = nullptr;
};
}  // namespace detail

/// An arm: the chain between two links of a URDF (6 or 7 joints).
class Chain : public detail::Owned<AsmcChain, asmc_chain_free> {
 public:
  Chain(const std::string &urdf_file, const std::string &base, const std::string &tip) {
    check(asmc_chain_from_urdf_file(urdf_file.c_str(), base.c_str(), tip.c_str(), &p_), "asmc_chain_from_urdf_file");
  }
  std::size_t dof() const {
    std::size_t n = 0;
    check(asmc_chain_dof(p_, &n), "asmc_chain_dof");
    return n;
  }
  /// The tool's pose [x y z roll pitch yaw] at `q` (dof() angles).
  std::array<double, 6> pose(const double *q, std::size_t dof) const {
    std::array<double, 6> p{};
    check(asmc_chain_pose(p_, q, dof, p.data()), "asmc_chain_pose");
    return p;
  }
};

/// A controller's configuration from a preset, set and read by key.
class Config : public detail::Owned<AsmcConfig, asmc_config_free> {
 public:
  Config(AsmcControllerKind kind, const std::string &preset, std::size_t dof) {
    check(asmc_config_new(kind, preset.c_str(), dof, &p_), "asmc_config_new");
  }
  void set(const std::string &key, double value) {
    check(asmc_config_set(p_, key.c_str(), &value, 1), "asmc_config_set");
  }
  void set(const std::string &key, const std::vector<double> &values) {
    check(asmc_config_set(p_, key.c_str(), values.data(), values.size()), "asmc_config_set");
  }
  void set_text(const std::string &key, const std::string &value) {
    check(asmc_config_set_text(p_, key.c_str(), value.c_str()), "asmc_config_set_text");
  }
  std::vector<double> get(const std::string &key) const {
    std::size_t len = 0;
    std::vector<double> values(16);
    AsmcStatus s = asmc_config_get(p_, key.c_str(), values.data(), values.size(), &len);
    if (s == ASMC_STATUS_WRONG_SIZE && len > values.size()) {
      values.resize(len);
      s = asmc_config_get(p_, key.c_str(), values.data(), values.size(), &len);
    }
    check(s, "asmc_config_get");
    values.resize(len);
    return values;
  }
};

/// A controller (ASMC or admittance) on a chain.
class Controller : public detail::Owned<AsmcController, asmc_controller_free> {
 public:
  Controller(const Chain &chain, const Config &config) {
    check(asmc_controller_new(chain.handle(), config.handle(), &p_), "asmc_controller_new");
  }
};

/// Joint acceleration limits: `dof` joints at `value` rad/s^2 each.
inline std::vector<double> limits(std::size_t dof, double value) { return std::vector<double>(dof, value); }

/// The driver's tick around a copy of a controller.
class Driver : public detail::Owned<AsmcDriver, asmc_driver_free> {
 public:
  /// `max_acceleration` (rad/s^2, one per joint), optional `max_jerk`
  /// (rad/s^3; empty: none); `options` for the rest (its arrays are
  /// replaced by these).
  Driver(const Controller &controller, const std::vector<double> &max_acceleration,
         const std::vector<double> &max_jerk = {}, AsmcDriverOptions options = defaults()) {
    options.max_acceleration = max_acceleration.data();
    options.max_jerk = max_jerk.empty() ? nullptr : max_jerk.data();
    options.dof = max_acceleration.size();
    if (!max_jerk.empty() && max_jerk.size() != max_acceleration.size())
      throw Error(ASMC_STATUS_WRONG_SIZE, "asmc::Driver: max_jerk and max_acceleration differ in length");
    check(asmc_driver_new(controller.handle(), &options, &p_), "asmc_driver_new");
  }
  static AsmcDriverOptions defaults() {
    AsmcDriverOptions o;
    check(asmc_driver_options_default(&o), "asmc_driver_options_default");
    return o;
  }
  /// One cycle. Throws only on a bad argument (a null array, a wrong
  /// joint count); a NaN in the reading stops the arm and is reported in
  /// the tick's status instead.
  AsmcTick tick(const AsmcReading &reading) {
    AsmcTick t;
    AsmcStatus s = asmc_driver_tick(p_, &reading, &t);
    if (s != ASMC_STATUS_OK && s != ASMC_STATUS_NOT_FINITE) check(s, "asmc_driver_tick");
    return t;
  }
  void stop() { check(asmc_driver_stop(p_), "asmc_driver_stop"); }
  void restart() { check(asmc_driver_restart(p_), "asmc_driver_restart"); }
  void tare(unsigned ticks) { check(asmc_driver_tare(p_, ticks), "asmc_driver_tare"); }
  void hold(const double *qd, std::size_t dof) { check(asmc_driver_hold(p_, qd, dof), "asmc_driver_hold"); }
  std::string stop_reason() const {
    std::size_t len = 0;
    std::string text(256, '\0');
    AsmcStatus s = asmc_driver_stop_reason(p_, text.data(), text.size(), &len);
    if (s == ASMC_STATUS_WRONG_SIZE) {
      text.assign(len + 1, '\0');
      s = asmc_driver_stop_reason(p_, text.data(), text.size(), &len);
    }
    check(s, "asmc_driver_stop_reason");
    text.resize(len);
    return text;
  }
};

}  // namespace asmc

#endif  // ASMC_HPP
