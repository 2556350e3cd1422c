// The viewer's scene: what animation.cpp draws with gnuplot, as coordinates per step for the
// page's SVG (the page computes no geometry, it moves shapes).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ncp/error.hpp"
#include "report/cheetah_pose.hpp"
#include "report/drawing.hpp"
#include "report/viewer.hpp"

namespace ncp::report {
namespace {

using nlohmann::json;

constexpr int kDigits = 6;

double obs(const Trace& trace, int t, int i) {
  if (i >= trace.observation_size)
    throw Error(fmt::format("the trace has {} observations; the scene needs observation {}",
                            trace.observation_size, i));
  return trace.observations[t][i];
}

json series(const Trace& trace, const auto& value_at) {
  json out = json::array();
  for (int t = 0; t < trace.size(); ++t) out.push_back(rounded(value_at(t), kDigits));
  return out;
}

json polyline(double lo, double hi, const auto& height) {
  json points = json::array();
  constexpr int kSamples = 300;
  for (int i = 0; i <= kSamples; ++i) {
    const double x = lo + (hi - lo) * i / kSamples;
    points.push_back({rounded(x, kDigits), rounded(height(x), kDigits)});
  }
  return points;
}

// A cart with a pole on a rail; theta_sign: +1 when positive angles tip towards +x.
struct CartPole {
  double view_x, view_lo, view_hi, rail, pole, half_width, theta_sign;
};

json cart_pole(const Trace& trace, const CartPole& c, const auto& theta_at) {
  json scene{{"kind", "cart_pole"},
             {"view", {-c.view_x, c.view_x, c.view_lo, c.view_hi}},
             {"rail", c.rail},
             {"half_width", c.half_width}};
  scene["x"] = series(trace, [&](int t) { return obs(trace, t, 0); });
  scene["theta"] = series(trace, theta_at);
  scene["tip_x"] = series(trace, [&](int t) {
    return obs(trace, t, 0) + c.theta_sign * c.pole * std::sin(theta_at(t));
  });
  scene["tip_y"] = series(trace, [&](int t) { return c.pole * std::cos(theta_at(t)); });
  return scene;
}

json mountain_car(const Trace& trace, double lo, double hi, json view, double goal, double size,
                  double (*height)(double)) {
  json scene{{"kind", "car"},
             {"view", std::move(view)},
             {"track", polyline(lo, hi, height)},
             {"goal", {goal, rounded(height(goal), kDigits)}},
             {"radius", size}};
  scene["x"] = series(trace, [&](int t) { return obs(trace, t, 0); });
  scene["y"] = series(trace, [&](int t) { return height(obs(trace, t, 0)) + size; });
  scene["v"] = series(trace, [&](int t) { return obs(trace, t, 1); });
  return scene;
}

double gym_height(double x) {
  return std::sin(3 * x) * 0.45 + 0.55;
}
double rllab_height(double x) {
  return 1 - std::cos(std::numbers::pi * x / 2);
}

// The rover's path so far is the whole path drawn with a dash as long as the distance
// travelled by then (one attribute per frame, however long the episode).
json rover(const Environment& env, const Trace& trace) {
  json scene{{"kind", "rover"}};
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;
  json landmarks = json::array();
  for (const auto& [x, y] : env.landmarks()) {
    landmarks.push_back({x, y});
    lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
    lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
  }
  json path = json::array(), travelled = json::array();
  double distance = 0;
  for (int t = 0; t < trace.size(); ++t) {
    const double x = obs(trace, t, 0), y = obs(trace, t, 1);
    if (t > 0) distance += std::hypot(x - obs(trace, t - 1, 0), y - obs(trace, t - 1, 1));
    path.push_back({rounded(x, kDigits), rounded(y, kDigits)});
    travelled.push_back(rounded(distance, kDigits));
    if (std::isfinite(x)) lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
    if (std::isfinite(y)) lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
  }
  const double margin = 0.1;
  scene["view"] = {lo_x - margin, hi_x + margin, lo_y - margin, hi_y + 2 * margin};
  scene["landmarks"] = std::move(landmarks);
  scene["path"] = std::move(path);
  scene["travelled"] = std::move(travelled);
  scene["theta"] = series(trace, [&](int t) { return obs(trace, t, 2); });
  return scene;
}

// The eight capsules per step, the camera following the torso (x summed from the observed
// forward velocity, as animation.cpp does: the body's x is not observed).
json cheetah(const Trace& trace) {
  json scene{{"kind", "cheetah"}, {"view", {-2, 2, -0.3, 1.5}}};
  scene["colours"] = {"#1f77b4", "#1f77b4", "#d62728", "#d62728",
                      "#d62728", "#2ca02c", "#2ca02c", "#2ca02c"};
  json camera = json::array(), segments = json::array();
  double x = 0;
  std::vector<double> pose(8);
  for (int t = 0; t < trace.size(); ++t) {
    if (t > 0) x += 0.05 * obs(trace, t - 1, 8);
    for (int i = 0; i < 8; ++i) pose[i] = obs(trace, t, i);
    camera.push_back(rounded(x, kDigits));
    json step = json::array();
    for (const auto& s : cheetah_segments(x, pose))
      for (double v : {s.x0, s.z0, s.x1, s.z1}) step.push_back(rounded(v, kDigits));
    segments.push_back(std::move(step));
  }
  scene["camera"] = std::move(camera);
  scene["segments"] = std::move(segments);
  scene["v"] = series(trace, [&](int t) { return obs(trace, t, 8); });
  return scene;
}

}  // namespace

double rounded(double value, int digits) {
  if (!std::isfinite(value) || value == 0) return value;
  return std::stod(fmt::format("{:.{}g}", value, digits));
}

json scene_data(const Environment* env, const Trace& trace) {
  const Scene scene = env ? env->scene() : Scene::none;
  json out;
  switch (scene) {
    case Scene::roboschool_pendulum:
      out = cart_pole(trace, {1.3, -0.3, 0.9, 1.0, 0.6, 0.1, 1.0},
                      [&](int t) { return std::atan2(obs(trace, t, 3), obs(trace, t, 2)); });
      break;
    case Scene::mujoco_pendulum:
      out = cart_pole(trace, {1.3, -0.3, 0.9, 1.0, 0.6, 0.1, 1.0},
                      [&](int t) { return obs(trace, t, 1); });
      break;
    case Scene::rllab_cart_pole:
      out = cart_pole(trace, {2.6, -0.5, 1.3, 2.4, 1.0, 0.29, -1.0},
                      [&](int t) { return obs(trace, t, 2); });
      break;
    case Scene::gym_mountain_car:
      out = mountain_car(trace, -1.2, 0.6, {-1.2, 0.6, 0.0, 1.15}, 0.45, 0.03, gym_height);
      break;
    case Scene::rllab_mountain_car:
      out = mountain_car(trace, -2, 2, {-2.0, 2.0, -0.1, 2.2}, 0.6, 0.06, rllab_height);
      break;
    case Scene::rover:
      out = rover(*env, trace);
      break;
    case Scene::half_cheetah:
      out = cheetah(trace);
      break;
    case Scene::none:
      out = {{"kind", "none"}};
      break;
  }
  out["seconds_per_step"] = step_seconds(scene);
  return out;
}

}  // namespace ncp::report
