#pragma once
// The half cheetah's pose in its plane, drawn from an observation (the environment knows
// nothing of drawing): the eight capsules of models/half-cheetah.xml as line segments.
#include <array>
#include <span>

namespace ncp::report {

struct PlanarSegment {
  double x0, z0, x1, z1;  // metres; z up
};

// Observation of HalfCheetah (rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot, ...)
// with the torso at `x` (not observed: the caller integrates the velocity): torso, head,
// bthigh, bshin, bfoot, fthigh, fshin, ffoot, each from one end of its capsule to the other.
std::array<PlanarSegment, 8> cheetah_segments(double x, std::span<const double> observation);

}  // namespace ncp::report
