#include "env/parking.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "env/embedded_data.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp::env {
namespace {

constexpr float kLinearScale = 0.16f;   // m/s at a_lin = 1
constexpr float kAngularScale = 0.18f;  // rad/s at a_ang = 1
constexpr float kLinearDelay = 0.150f;  // s from command to effect
constexpr float kAngularDelay = 0.100f;
constexpr float kLinearAccel = 0.31f;   // m/s^2
constexpr float kAngularAccel = 1.25f;  // rad/s^2
constexpr float kHalfPi = std::numbers::pi_v<float> / 2;
constexpr double kStepSeconds = 0.1;  // the start signal's clock, in double precision

float approach(float current, float target, float max_change) {
  return current + std::clamp(target - current, -max_change, max_change);
}

}  // namespace

Trajectory parse_trajectory(std::string_view text, std::string_view source) {
  Trajectory points;
  const auto lines = detail::split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto line = detail::trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    const auto words = detail::split_words(line);
    const auto fail = [&](std::string_view what) {
      throw Error(fmt::format("{}:{}: {} (expected \"t x y [theta]\")", source, i + 1, what));
    };
    if (words.size() < 3 || words.size() > 4) fail(fmt::format("{} numbers", words.size()));
    float values[4] = {0, 0, 0, 0};
    for (std::size_t k = 0; k < words.size(); ++k) {
      const auto v = detail::parse_double(words[k]);
      if (!v) fail(fmt::format("'{}' is not a number", words[k]));
      values[k] = static_cast<float>(*v);
    }
    Checkpoint c{values[0], values[1], values[2], std::nullopt};
    if (words.size() == 4) c.theta = values[3];
    if (!points.empty() && c.t < points.back().t) fail("times must not decrease");
    points.push_back(c);
  }
  if (points.empty()) throw Error(fmt::format("{}: no checkpoints", source));
  return points;
}

std::shared_ptr<const Trajectory> reference_trajectory() {
  static const auto trajectory = [] {
    constexpr std::string_view path = "tasks/parking-checkpoints.dat";
    return std::make_shared<const Trajectory>(parse_trajectory(embedded_text(path), path));
  }();
  return trajectory;
}

// ---- Rover --------------------------------------------------------------------------------

void Rover::reset() {
  *this = Rover();
}

void Rover::step(float a_lin, float a_ang) {
  linear_.push_back({t + kLinearDelay, kLinearScale * std::clamp(a_lin, -1.0f, 1.0f)});
  angular_.push_back({t + kAngularDelay, kAngularScale * std::clamp(a_ang, -1.0f, 1.0f)});
  for (int i = 0; i < kSubsteps; ++i) substep();
}

void Rover::substep() {
  t += kDt;
  // At most one due command per actuator and substep, as the original.
  if (!linear_.empty() && t >= linear_.front().due) {
    v_want = linear_.front().value;
    linear_.pop_front();
  }
  if (!angular_.empty() && t >= angular_.front().due) {
    w_want = angular_.front().value;
    angular_.pop_front();
  }
  v = approach(v, v_want, kLinearAccel * kDt);
  w = approach(w, w_want, kAngularAccel * kDt);
  x += kDt * std::cos(theta) * v;
  y += kDt * std::sin(theta) * v;
  theta += kDt * w;
  if (theta > kHalfPi) theta -= 2 * kHalfPi;
  if (theta < -kHalfPi) theta += 2 * kHalfPi;
}

// ---- Parking environment ------------------------------------------------------------------

std::vector<std::array<double, 2>> Parking::landmarks() const {
  std::vector<std::array<double, 2>> points;
  for (const auto& c : *trajectory_) points.push_back({c.x, c.y});
  return points;
}

Parking::Parking(std::shared_ptr<const Trajectory> trajectory)
    : trajectory_(std::move(trajectory)) {
  if (!trajectory_ || trajectory_->empty()) throw Error("parking: the trajectory is empty");
}

std::vector<Bounds> Parking::observation_bounds() const {
  const double inf = HUGE_VAL;
  return {{-inf, inf}, {-inf, inf}, {-std::numbers::pi / 2, std::numbers::pi / 2}, {0, 1}};
}

void Parking::observe(std::span<double> observation) const {
  observation[0] = rover_.x;
  observation[1] = rover_.y;
  observation[2] = rover_.theta;
  // Shows in the observation after step 30, so the 31st action is the first to see it.
  observation[3] = steps_ * kStepSeconds >= kStartDelay ? 1.0 : 0.0;
}

void Parking::reset(std::uint64_t /*seed: the task is deterministic*/,
                    std::span<double> observation) {
  rover_.reset();
  next_checkpoint_ = 0;
  steps_ = 0;
  observe(observation);
}

StepResult Parking::step(std::span<const double> action, std::span<double> observation) {
  rover_.step(static_cast<float>(action[0]), static_cast<float>(action[1]));
  ++steps_;
  observe(observation);
  StepResult result;
  // Only the next checkpoint counts; it is scored once its time has come.
  if (next_checkpoint_ < trajectory_->size()) {
    const Checkpoint& c = (*trajectory_)[next_checkpoint_];
    if (rover_.t >= c.t) {
      const float dx = c.x - rover_.x, dy = c.y - rover_.y;
      float error = dx * dx + dy * dy;
      if (c.theta) error += (*c.theta - rover_.theta) * (*c.theta - rover_.theta);
      result.reward = -static_cast<double>(error);
      ++next_checkpoint_;
    }
  }
  result.terminated = next_checkpoint_ >= trajectory_->size();
  return result;
}

}  // namespace ncp::env
