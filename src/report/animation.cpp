// Animations of one episode, drawn from the observations of its trace (the environments know
// nothing of drawing). One gnuplot script renders every frame into an animated GIF; ffmpeg,
// when present, turns it into an MP4.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"
#include "report/cheetah_pose.hpp"
#include "report/drawing.hpp"
#include "report/tools.hpp"

namespace ncp::report {

double step_seconds(Scene scene) {
  switch (scene) {
    case Scene::mujoco_pendulum:
      return 0.04;
    case Scene::roboschool_pendulum:
      return 0.0165;
    case Scene::rllab_cart_pole:
    case Scene::rllab_mountain_car:
      return 0.05;
    case Scene::rover:
      return 0.1;
    case Scene::half_cheetah:
      return 0.05;
    default:
      return 0.02;  // Gym's mountain car has no time unit; 50 steps per second
  }
}

namespace {

double obs(const Trace& trace, int t, int i) {
  if (i >= trace.observation_size)
    throw Error(fmt::format("the trace has {} observations; the scene needs observation {}",
                            trace.observation_size, i));
  return trace.observations[t][i];
}

std::string caption(const Trace& trace, int t, const std::string& state) {
  double reward = 0;
  for (int s = 0; s <= t; ++s) reward += trace.rewards[s];
  return fmt::format("set title TITLE.\"\\n\".{}\n",
                     gnuplot_text(fmt::format("step {}  {}  action {:+.2f}  return so far {:.2f}",
                                              trace.steps[t], state, trace.actions[t][0], reward)));
}

// A cart with a pole on a rail; theta_sign: +1 when positive angles tip towards +x.
std::string pendulum_frame(double x, double theta, double theta_sign, double pole,
                           double half_width) {
  const double top_x = x + theta_sign * pole * std::sin(theta), top_y = pole * std::cos(theta);
  return fmt::format(
      "set object 1 rect center {},0 size {},{} fc rgb '#1f77b4' fs solid 0.8 front\n"
      "set arrow 1 from {},0 to {},{} nohead lw 5 lc rgb '#d62728' front\n"
      "set object 2 circle at {},0 size {} fc rgb 'black' fs solid front\n",
      x, 2 * half_width, half_width, x, top_x, top_y, x, half_width / 6);
}

std::string car_frame(double x, double y, double size) {
  return fmt::format("set object 1 circle at {},{} size {} fc rgb '#1f77b4' fs solid front\n", x,
                     y + size, size);
}

// The cheetah's eight capsules and a camera that follows it (the x axis's labels show its
// speed). Its x is not observed: the observed forward velocity (obs[8]) summed over
// the steps so far, times the 0.05 s step, which is close to but not exactly the body's x.
std::string cheetah_frame(const Trace& trace, int t) {
  double x = 0;
  for (int s = 0; s < t; ++s) x += 0.05 * obs(trace, s, 8);
  std::vector<double> pose(8);
  for (int i = 0; i < 8; ++i) pose[i] = obs(trace, t, i);
  std::string out = fmt::format("set xrange [{}:{}]\n", x - 2, x + 2);
  const auto segments = cheetah_segments(x, pose);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& g = segments[i];
    const char* colour = i < 2 ? "#1f77b4" : (i < 5 ? "#d62728" : "#2ca02c");  // body, back, front
    out += fmt::format("set arrow {} from {},{} to {},{} nohead lw 6 lc rgb '{}' front\n", i + 1,
                       g.x0, g.z0, g.x1, g.z1, colour);
  }
  return out + caption(trace, t, fmt::format("x {:+.2f} m  v {:+.2f} m/s", x, obs(trace, t, 8)));
}

// The static part of the scene and the plot command drawn on every frame.
struct SceneSetup {
  std::string setup;
  std::string plot;
};

SceneSetup setup_for(Scene scene, const Environment& env, const Trace& trace,
                     const fs::path& stem) {
  switch (scene) {
    case Scene::roboschool_pendulum:
    case Scene::mujoco_pendulum:
      return {
          "set xrange [-1.3:1.3]\nset yrange [-0.3:0.9]\nset size ratio -1\nset xlabel 'x [m]'\n"
          "set arrow 10 from -1,-0.12 to -1,0.12 nohead lw 2 lc rgb 'gray'\n"
          "set arrow 11 from 1,-0.12 to 1,0.12 nohead lw 2 lc rgb 'gray'\nunset ytics\n",
          "plot 0 with lines lw 2 lc rgb 'gray' notitle\n"};
    case Scene::rllab_cart_pole:
      return {
          "set xrange [-2.6:2.6]\nset yrange [-0.5:1.3]\nset size ratio -1\nset xlabel 'x [m]'\n"
          "set arrow 10 from -2.4,-0.2 to -2.4,0.2 nohead lw 2 lc rgb 'gray'\n"
          "set arrow 11 from 2.4,-0.2 to 2.4,0.2 nohead lw 2 lc rgb 'gray'\nunset ytics\n",
          "plot 0 with lines lw 2 lc rgb 'gray' notitle\n"};
    case Scene::gym_mountain_car:
      return {
          "set xrange [-1.2:0.6]\nset yrange [0:1.15]\nset xlabel 'position'\nset ylabel "
          "'height'\nset samples 300\n"
          "set arrow 10 from 0.45,sin(1.35)*0.45+0.55 to 0.45,sin(1.35)*0.45+0.68 lw 2 lc rgb "
          "'#2ca02c' nohead\nset label 10 'goal' at 0.45,sin(1.35)*0.45+0.71 center\n",
          "plot [-1.2:0.6] sin(3*x)*0.45+0.55 with lines lw 2 lc rgb 'black' notitle\n"};
    case Scene::rllab_mountain_car:
      return {
          "set xrange [-2:2]\nset yrange [-0.1:2.2]\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
          "set samples 300\nset arrow 10 from 0.6,1-cos(0.3*pi) to 0.6,1.25-cos(0.3*pi) lw 2 "
          "lc rgb '#2ca02c' nohead\nset label 10 'goal' at 0.6,1.3-cos(0.3*pi) center\n",
          "plot [-2:2] 1-cos(pi*x/2) with lines lw 2 lc rgb 'black' notitle\n"};
    case Scene::rover: {
      const auto landmarks = env.landmarks();
      std::string checkpoints = "index,x,y\n";
      for (std::size_t i = 0; i < landmarks.size(); ++i)
        checkpoints += fmt::format("{},{},{}\n", i, landmarks[i][0], landmarks[i][1]);
      const auto checkpoints_file = fs::path(stem).concat("-checkpoints.csv");
      write_text_file_atomically(checkpoints_file, checkpoints);
      std::string path = "step,x,y,theta\n";
      double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;
      for (const auto& [x, y] : landmarks) {
        lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
        lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
      }
      for (int t = 0; t < trace.size(); ++t) {
        path += fmt::format("{},{},{},{}\n", trace.steps[t], obs(trace, t, 0), obs(trace, t, 1),
                            obs(trace, t, 2));
        lo_x = std::min(lo_x, obs(trace, t, 0)), hi_x = std::max(hi_x, obs(trace, t, 0));
        lo_y = std::min(lo_y, obs(trace, t, 1)), hi_y = std::max(hi_y, obs(trace, t, 1));
      }
      const auto path_file = fs::path(stem).concat("-path.csv");
      write_text_file_atomically(path_file, path);
      const double margin = 0.1;
      return {fmt::format("set datafile separator ','\nset size ratio -1\nset xrange [{}:{}]\n"
                          "set yrange [{}:{}]\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
                          "set key outside below\nset grid\n",
                          lo_x - margin, hi_x + margin, lo_y - margin, hi_y + 2 * margin),
              fmt::format("plot {} skip 1 using 2:3 with linespoints pt 7 ps 0.7 lc rgb '#7f7f7f' "
                          "title 'checkpoints', \\\n     {} skip 1 every ::0::FRAME using 2:3 "
                          "with lines lw 2 lc rgb '#1f77b4' title 'rover'\n",
                          gnuplot_string(checkpoints_file.filename()),
                          gnuplot_string(path_file.filename()))};
    }
    case Scene::half_cheetah:
      return {
          "set yrange [-0.3:1.5]\nset size ratio -1\nunset ytics\n"
          "set xlabel 'x [m], summed from the observed velocity'\n",
          "plot 0 with lines lw 2 lc rgb 'gray' notitle\n"};
    case Scene::none:
      break;
  }
  return {};
}

std::string frame(Scene scene, const Trace& trace, int t) {
  switch (scene) {
    case Scene::roboschool_pendulum:
    case Scene::mujoco_pendulum: {
      const bool v5 = scene == Scene::mujoco_pendulum;
      const double theta = v5 ? obs(trace, t, 1) : std::atan2(obs(trace, t, 3), obs(trace, t, 2));
      return pendulum_frame(obs(trace, t, 0), theta, 1.0, 0.6, 0.1) +
             caption(trace, t, fmt::format("x {:+.2f}  theta {:+.3f}", obs(trace, t, 0), theta));
    }
    case Scene::rllab_cart_pole:
      return pendulum_frame(obs(trace, t, 0), obs(trace, t, 2), -1.0, 1.0, 0.29) +
             caption(trace, t,
                     fmt::format("x {:+.2f}  theta {:+.3f}", obs(trace, t, 0), obs(trace, t, 2)));
    case Scene::gym_mountain_car: {
      const double x = obs(trace, t, 0);
      return car_frame(x, std::sin(3 * x) * 0.45 + 0.55, 0.03) +
             caption(trace, t, fmt::format("x {:+.3f}  v {:+.4f}", x, obs(trace, t, 1)));
    }
    case Scene::rllab_mountain_car: {
      const double x = obs(trace, t, 0);
      return car_frame(x, 1 - std::cos(std::numbers::pi * x / 2), 0.06) +
             caption(trace, t, fmt::format("x {:+.3f}  v {:+.3f}", x, obs(trace, t, 1)));
    }
    case Scene::rover: {
      const double x = obs(trace, t, 0), y = obs(trace, t, 1), theta = obs(trace, t, 2);
      return fmt::format(
                 "set object 1 circle at {},{} size 0.02 fc rgb '#d62728' fs solid front\n"
                 "set arrow 1 from {},{} to {},{} lw 2 lc rgb '#d62728' front\n",
                 x, y, x, y, x + 0.08 * std::cos(theta), y + 0.08 * std::sin(theta)) +
             caption(trace, t,
                     fmt::format("t {:.1f} s  heading {:+.2f}", 0.1 * trace.steps[t], theta));
    }
    case Scene::half_cheetah:
      return cheetah_frame(trace, t);
    case Scene::none:
      break;
  }
  return {};
}

bool drawn(Scene scene) {
  return scene != Scene::none;
}

}  // namespace

std::unique_ptr<Environment> built_in_environment(std::string_view environment) {
  try {
    return make_environment(environment);
  } catch (const Error&) {
    return nullptr;
  }
}

bool has_scene(std::string_view environment) {
  const auto env = built_in_environment(environment);
  return env && drawn(env->scene());
}

Animation animate_episode(const Tools& tools, const Trace& trace, const Task& task,
                          const fs::path& stem, int max_frames) {
  const auto env = built_in_environment(task.environment);
  const Scene scene = env ? env->scene() : Scene::none;
  if (!drawn(scene))
    throw Error(fmt::format(
        "no animation scene for environment '{}' (the built-in environments name "
        "their scenes: the pendulums, cart-pole, both mountain cars, parking, the cheetah)",
        task.environment));
  tools.require_gnuplot();
  if (trace.size() == 0) throw Error("cannot animate an empty trace");
  const int stride = std::max(1, (trace.size() + max_frames - 1) / std::max(1, max_frames));
  const int delay =
      std::clamp(static_cast<int>(std::lround(100 * step_seconds(scene) * stride)), 2, 50);
  Animation animation{fs::path(stem).concat(".gif"), {}};
  const auto setup = setup_for(scene, *env, trace, stem);
  std::string script = fmt::format(
      "# Drawn by ncp from the episode's observations.\ncd {}\nset term gif animate delay {} "
      "size 640,400 font 'DejaVuSans,10' noenhanced\nset output {}\nTITLE = {}\n{}",
      gnuplot_string(fs::absolute(stem).parent_path()), delay,
      gnuplot_string(animation.gif.filename()),
      gnuplot_text(fmt::format("{} ({})", task.name, task.environment)), setup.setup);
  std::vector<int> frames;
  for (int t = 0; t < trace.size(); t += stride) frames.push_back(t);
  if (frames.back() != trace.size() - 1) frames.push_back(trace.size() - 1);
  for (int t : frames) {
    std::string plot = setup.plot;
    const auto at = plot.find("FRAME");
    if (at != std::string::npos) plot.replace(at, 5, std::to_string(t));
    script += frame(scene, trace, t) + plot;
  }
  script += "unset output\n";
  const auto script_path = fs::path(stem).concat(".gp");
  write_text_file_atomically(script_path, script);
  run_tool(tools.gnuplot, {script_path.string()}, fs::path(stem).concat(".log"));
  if (!tools.ffmpeg.empty()) {
    animation.mp4 = fs::path(stem).concat(".mp4");
    run_tool(
        tools.ffmpeg,
        {"-y", "-loglevel", "error", "-i", animation.gif.string(), "-movflags", "+faststart",
         "-pix_fmt", "yuv420p", "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", animation.mp4.string()},
        fs::path(stem).concat("-ffmpeg.log"));
  }
  return animation;
}

}  // namespace ncp::report
