#include "env/rllab_box2d.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "ncp/random.hpp"

namespace ncp::env {
namespace {

constexpr double kPi = std::numbers::pi;

// ---- mountain car geometry ----
constexpr float kTrackY = 1.0f;  // the track body's origin
constexpr float kCartHalfWidth = 0.2f, kCartHalfHeight = 0.1f;
constexpr float kCartStartY = 0.05f;  // slightly inside the track, pushed out at first
constexpr double kGoalX = 0.6, kMaxX = 2.0;

// ---- cart-pole geometry ----
constexpr float kCartPoleHalfWidth = 0.57735f, kCartPoleHalfHeight = 0.43301f;
constexpr float kPoleHalfWidth = 0.05f, kPoleHalfLength = 0.5f;
constexpr float kPivotY = 2 * kCartPoleHalfHeight;  // on the cart's top face
constexpr double kMaxCartX = 2.4, kMaxPoleAngle = 0.2;

b2Body* add_body(b2World& world, b2BodyType type, b2Vec2 position) {
  b2BodyDef def;
  def.type = type;
  def.position = position;
  return world.CreateBody(&def);
}

// The track's 201 points, right to left (see MountainCarRllab::build_world), computed once.
const std::vector<b2Vec2>& track_points() {
  static const std::vector<b2Vec2> points = [] {
    std::vector<b2Vec2> p;
    for (int i = 100; i >= -100; --i)
      p.emplace_back(0.02f * static_cast<float>(i),
                     static_cast<float>(std::sin((i / 100.0 - 0.5) * kPi)));
    return p;
  }();
  return points;
}

}  // namespace

Box2dWorld::Box2dWorld() : world_(std::make_unique<b2World>(b2Vec2(0.0f, -10.0f))) {
  world_->SetWarmStarting(true);
  world_->SetContinuousPhysics(true);
}

Box2dWorld::~Box2dWorld() = default;

void Box2dWorld::step() {
  world_->Step(kTimeStep, 8, 3);
}

// ---- Mountain car (rllab) -----------------------------------------------------------------

RllabBox2dEnvironment::RllabBox2dEnvironment() = default;
RllabBox2dEnvironment::~RllabBox2dEnvironment() = default;

MountainCarRllab::MountainCarRllab() {
  build_world();
}

double MountainCarRllab::track_height(double x) {
  return 1.0 - std::cos(kPi * x / 2.0);
}

void MountainCarRllab::build_world() {
  world_ = std::make_unique<Box2dWorld>();
  b2World& world = world_->world();
  // rllab lists the track points left to right; Box2D 2.4 chains collide only on the right
  // of each edge, so the points go right to left to face upwards (the cart would fall
  // through otherwise). Ghost vertices continue the end segments.
  const std::vector<b2Vec2>& points = track_points();
  const b2Vec2 before = points.front() + (points.front() - points[1]);
  const b2Vec2 after = points.back() + (points.back() - points[points.size() - 2]);
  b2ChainShape chain;
  chain.CreateChain(points.data(), static_cast<int32>(points.size()), before, after);
  b2FixtureDef track_fixture;
  track_fixture.shape = &chain;
  track_fixture.friction = 0.2f;
  add_body(world, b2_staticBody, {0.0f, kTrackY})->CreateFixture(&track_fixture);

  b2PolygonShape box;
  box.SetAsBox(kCartHalfWidth, kCartHalfHeight);
  b2FixtureDef cart_fixture;
  cart_fixture.shape = &box;
  cart_fixture.density = 5.0f;
  cart_fixture.friction = 0.0005f;
  cart_ = add_body(world, b2_dynamicBody, {0.0f, kCartStartY});
  cart_->CreateFixture(&cart_fixture);
}

std::vector<Bounds> MountainCarRllab::observation_bounds() const {
  const double inf = HUGE_VAL;
  return {{-kMaxX, kMaxX}, {-inf, inf}};
}

void MountainCarRllab::observe(std::span<double> observation) const {
  observation[0] = cart_->GetPosition().x;
  observation[1] = cart_->GetLinearVelocity().x;
}

void MountainCarRllab::reset_with_velocity(double x_velocity, std::span<double> observation) {
  build_world();  // a fresh world: nothing of the last episode carries over
  cart_->SetLinearVelocity({static_cast<float>(x_velocity), 0.0f});
  observe(observation);
}

void MountainCarRllab::reset(std::uint64_t seed, std::span<double> observation) {
  Random random(seed);
  reset_with_velocity(random.uniform(-1.0, 1.0), observation);
}

StepResult MountainCarRllab::step(std::span<const double> action, std::span<double> observation) {
  const auto force = static_cast<float>(std::clamp(action[0], -1.0, 1.0));
  // Along the cart's own x axis, which tilts with the slope; Box2D clears forces each step.
  cart_->ApplyForce(force * cart_->GetWorldVector({1.0f, 0.0f}), cart_->GetWorldCenter(), true);
  world_->step();
  observe(observation);
  const double x = cart_->GetPosition().x;
  StepResult result;
  result.reward = -1.0 + cart_->GetPosition().y;
  result.terminated = x >= kGoalX || std::abs(x) >= kMaxX;
  return result;
}

// ---- Cart-pole (rllab) --------------------------------------------------------------------

CartPoleRllab::CartPoleRllab() {
  build_world();
}

void CartPoleRllab::build_world() {
  world_ = std::make_unique<Box2dWorld>();
  b2World& world = world_->world();
  // Nothing collides: joined bodies do not, and the pole shares a negative group with the track.
  b2PolygonShape track_box;
  track_box.SetAsBox(100.0f, 0.1f);
  b2FixtureDef track_fixture;
  track_fixture.shape = &track_box;
  track_fixture.filter.groupIndex = -1;
  b2Body* track = add_body(world, b2_staticBody, {0.0f, kCartPoleHalfHeight});
  track->CreateFixture(&track_fixture);

  b2PolygonShape cart_box;
  cart_box.SetAsBox(kCartPoleHalfWidth, kCartPoleHalfHeight);
  b2FixtureDef cart_fixture;
  cart_fixture.shape = &cart_box;
  cart_fixture.density = 1.0f;
  cart_ = add_body(world, b2_dynamicBody, {0.0f, kCartPoleHalfHeight});
  cart_->CreateFixture(&cart_fixture);

  b2PolygonShape pole_box;  // from the pivot (the body origin) upwards
  pole_box.SetAsBox(kPoleHalfWidth, kPoleHalfLength, {0.0f, kPoleHalfLength}, 0.0f);
  b2FixtureDef pole_fixture;
  pole_fixture.shape = &pole_box;
  pole_fixture.density = 1.0f;
  pole_fixture.filter.groupIndex = -1;
  pole_ = add_body(world, b2_dynamicBody, {0.0f, kPivotY});
  pole_->CreateFixture(&pole_fixture);

  b2PrismaticJointDef slider;  // along x, no limits; it also keeps the cart from rotating
  slider.Initialize(track, cart_, cart_->GetPosition(), {1.0f, 0.0f});
  world.CreateJoint(&slider);
  b2RevoluteJointDef hinge;  // free, no limit, no motor
  hinge.Initialize(cart_, pole_, {0.0f, kPivotY});
  world.CreateJoint(&hinge);
}

std::vector<Bounds> CartPoleRllab::observation_bounds() const {
  const double inf = HUGE_VAL;
  return {{-kMaxCartX, kMaxCartX}, {-inf, inf}, {-kMaxPoleAngle, kMaxPoleAngle}, {-inf, inf}};
}

void CartPoleRllab::observe(std::span<double> observation) const {
  observation[0] = cart_->GetPosition().x;
  observation[1] = cart_->GetLinearVelocity().x;
  observation[2] = pole_->GetAngle();
  observation[3] = pole_->GetAngularVelocity();
}

void CartPoleRllab::reset_to(double x, double x_dot, double theta, double theta_dot,
                             std::span<double> observation) {
  build_world();
  // As rllab: the cart's position/velocity and the pole's angle/rate are set; the pole body
  // keeps its own position and linear velocity and the joints pull it along.
  cart_->SetTransform({static_cast<float>(x), cart_->GetPosition().y}, 0.0f);
  cart_->SetLinearVelocity({static_cast<float>(x_dot), 0.0f});
  pole_->SetTransform(pole_->GetPosition(), static_cast<float>(theta));
  pole_->SetAngularVelocity(static_cast<float>(theta_dot));
  observe(observation);
}

void CartPoleRllab::reset(std::uint64_t seed, std::span<double> observation) {
  Random random(seed);
  constexpr double bounds[4] = {2.4, 4.0, 0.2, 4.0};
  double s[4];
  for (int i = 0; i < 4; ++i) s[i] = random.uniform(-0.05 * bounds[i], 0.05 * bounds[i]);
  reset_to(s[0], s[1], s[2], s[3], observation);
}

StepResult CartPoleRllab::step(std::span<const double> action, std::span<double> observation) {
  const double force = kForceScale * std::clamp(action[0], -1.0, 1.0);
  cart_->ApplyForce({static_cast<float>(force), 0.0f}, cart_->GetWorldCenter(), true);
  world_->step();
  observe(observation);
  StepResult result;
  const double theta = pole_->GetAngle();
  result.terminated =
      std::abs(cart_->GetPosition().x) > kMaxCartX || std::abs(theta) > kMaxPoleAngle;
  result.reward = result.terminated ? 0.0 : 10.0 - (1.0 - std::cos(theta)) - 1e-5 * force * force;
  return result;
}

}  // namespace ncp::env

// ---- Box2D's step profiling, switched off ---------------------------------------------------
// Debian's libbox2d 2.4.1 times every b2World::Step phase and every b2TimeOfImpact call with
// b2Timer (two gettimeofday calls each, about 100 per mountain-car step: 14% of its time in a
// `perf` profile). The timings only feed b2World::GetProfile() and the b2_toiTime/b2_toiMaxTime
// counters, which nothing in ncp reads; they never touch the physics. The library calls b2Timer
// through its PLT, so these definitions in the executable take the place of the library's
// (ELF symbol interposition; the library stays Debian's). GetProfile() then reads zero, which
// the unit test Box2dWorld.StepTimersAreOff checks. Where the definitions are not exported
// (e.g. a module built with hidden visibility) the library's own timers run: slower, same
// results.
b2Timer::b2Timer() = default;
void b2Timer::Reset() {}
float b2Timer::GetMilliseconds() const {
  return 0.0f;
}
