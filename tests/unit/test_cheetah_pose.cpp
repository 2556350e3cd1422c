// The cheetah's drawing (report/cheetah_pose) against MuJoCo's own kinematics of the model the
// environment simulates: the same capsules in the same places for any pose.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "env/half_cheetah.hpp"
#include "env/mujoco_model.hpp"
#include "ncp/random.hpp"
#include "report/cheetah_pose.hpp"

namespace ncp {
namespace {

TEST(CheetahPose, EveryCapsuleIsWhereMujocoPutsIt) {
  const auto model = env::embedded_model(env::HalfCheetah::kModelPath);
  auto data = env::make_data(*model);
  Random random(5);
  for (int pose = 0; pose < 20; ++pose) {
    std::vector<double> qpos(9);
    for (double& q : qpos) q = random.uniform(-1.0, 1.0);
    for (int i = 0; i < 9; ++i) data->qpos[i] = qpos[i];
    mj_kinematics(model.get(), data.get());
    const std::vector<double> obs(qpos.begin() + 1, qpos.end());  // rootx is not observed
    const auto segments = report::cheetah_segments(qpos[0], obs);
    for (int g = 0; g < 8; ++g) {
      const int geom = g + 1;  // geom 0 is the floor
      const double* centre = data->geom_xpos + 3 * geom;
      const double* axes = data->geom_xmat + 9 * geom;  // row-major; column 2 is the long axis
      const double half = model->geom_size[3 * geom + 1];
      auto s = segments[g];
      SCOPED_TRACE(testing::Message() << "pose " << pose << " geom " << geom);
      // A segment has no direction (MuJoCo's axis of a `fromto` capsule may point either way).
      if (std::abs(s.x0 - (centre[0] - half * axes[2])) > 1e-9) {
        std::swap(s.x0, s.x1);
        std::swap(s.z0, s.z1);
      }
      EXPECT_NEAR(s.x0, centre[0] - half * axes[2], 1e-12);
      EXPECT_NEAR(s.z0, centre[2] - half * axes[8], 1e-12);
      EXPECT_NEAR(s.x1, centre[0] + half * axes[2], 1e-12);
      EXPECT_NEAR(s.z1, centre[2] + half * axes[8], 1e-12);
    }
  }
}

}  // namespace
}  // namespace ncp
