#include "report/cheetah_pose.hpp"

#include <cmath>

namespace ncp::report {
namespace {

// A body's frame in the plane: origin and angle about +y (MuJoCo's hinges here all turn about
// +y, which maps (x, z) to (x cos a + z sin a, -x sin a + z cos a)).
struct Frame {
  double x, z, angle;
  std::array<double, 2> apply(double px, double pz) const {
    const double c = std::cos(angle), s = std::sin(angle);
    return {x + px * c + pz * s, z - px * s + pz * c};
  }
  Frame child(double px, double pz, double joint) const {
    const auto [cx, cz] = apply(px, pz);
    return {cx, cz, angle + joint};
  }
};

// A capsule of the model: centre, `axisangle 0 1 0 a` turning its z axis, half-length.
struct Capsule {
  double x, z, axis_angle, half_length;
};

PlanarSegment segment(const Frame& body, const Capsule& c) {
  const double dx = c.half_length * std::sin(c.axis_angle);
  const double dz = c.half_length * std::cos(c.axis_angle);
  const auto [x0, z0] = body.apply(c.x - dx, c.z - dz);
  const auto [x1, z1] = body.apply(c.x + dx, c.z + dz);
  return {x0, z0, x1, z1};
}

}  // namespace

std::array<PlanarSegment, 8> cheetah_segments(double x, std::span<const double> obs) {
  // Body positions and capsules of models/half-cheetah.xml (a test compares them with
  // MuJoCo's own geom positions).
  const Frame torso{x, 0.7 + obs[0], obs[1]};
  const Frame bthigh = torso.child(-0.5, 0, obs[2]);
  const Frame bshin = bthigh.child(0.16, -0.25, obs[3]);
  const Frame bfoot = bshin.child(-0.28, -0.14, obs[4]);
  const Frame fthigh = torso.child(0.5, 0, obs[5]);
  const Frame fshin = fthigh.child(-0.14, -0.24, obs[6]);
  const Frame ffoot = fshin.child(0.13, -0.18, obs[7]);
  const double pi_2 = std::acos(0.0);
  return {segment(torso, {0, 0, pi_2, 0.5}),  // fromto -.5 0 0 .5 0 0: along x
          segment(torso, {0.6, 0.1, 0.87, 0.15}),
          segment(bthigh, {0.1, -0.13, -3.8, 0.145}),
          segment(bshin, {-0.14, -0.07, -2.03, 0.15}),
          segment(bfoot, {0.03, -0.097, -0.27, 0.094}),
          segment(fthigh, {-0.07, -0.12, 0.52, 0.133}),
          segment(fshin, {0.065, -0.09, -0.6, 0.106}),
          segment(ffoot, {0.045, -0.07, -0.6, 0.07})};
}

}  // namespace ncp::report
