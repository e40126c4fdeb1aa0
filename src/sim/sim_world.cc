#include "omniform/sim/sim_world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniform/controllers/config_adapters.h"
#include "omniform/sim/truck_drive.h"

namespace omniform::sim {

namespace {

// What a fixture belongs to, packed into Box2D's user-data pointer.
enum class Kind : uintptr_t { kGround = 0, kRobot = 1, kObstacle = 2, kObject = 3 };

uintptr_t Tag(Kind kind, size_t index) { return (static_cast<uintptr_t>(kind) << 24) | index; }
Kind KindOf(uintptr_t tag) { return static_cast<Kind>(tag >> 24); }
size_t IndexOf(uintptr_t tag) { return tag & 0xFFFFFF; }

b2Vec2 Vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }

// Mean distance from the centre of a uniform rectangle: the lever arm of its
// floor friction torque.
double MeanRadius(double length, double width) {
  constexpr int kGrid = 20;
  double sum = 0.0;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const double x = ((i + 0.5) / kGrid - 0.5) * length;
      const double y = ((j + 0.5) / kGrid - 0.5) * width;
      sum += std::hypot(x, y);
    }
  }
  return sum / (kGrid * kGrid);
}

}  // namespace

struct SimWorld::TruckBody {
  b2Body* body = nullptr;
  std::unique_ptr<TruckDrive> drive;
  bool restrained = false;
  int touching = 0;  // contacts in progress
};

struct SimWorld::ObjectBody {
  b2Body* body = nullptr;
  int touching = 0;  // truck contacts in progress
  std::vector<int> touching_by_truck;  // contacts in progress, by truck index (robot id − 1)
};

class SimWorld::ContactRecorder final : public b2ContactListener {
 public:
  explicit ContactRecorder(SimWorld& world) : world_(world) {}

  void BeginContact(b2Contact* contact) override { Count(contact, +1); }
  void EndContact(b2Contact* contact) override { Count(contact, -1); }

 private:
  void Count(b2Contact* contact, int delta) {
    const uintptr_t a = contact->GetFixtureA()->GetUserData().pointer;
    const uintptr_t b = contact->GetFixtureB()->GetUserData().pointer;
    const Kind ka = KindOf(a), kb = KindOf(b);
    if (ka != Kind::kRobot && kb != Kind::kRobot) return;  // object–obstacle: not the robots' business
    for (uintptr_t tag : {a, b}) {
      if (KindOf(tag) == Kind::kRobot) world_.trucks_[IndexOf(tag)]->touching += delta;
      if (KindOf(tag) == Kind::kObject) world_.objects_[IndexOf(tag)]->touching += delta;
    }
    if (ka == Kind::kObject || kb == Kind::kObject) {  // a truck and an object: which truck
      const uintptr_t object = ka == Kind::kObject ? a : b;
      const uintptr_t truck = ka == Kind::kObject ? b : a;
      world_.objects_[IndexOf(object)]->touching_by_truck[IndexOf(truck)] += delta;
    }
    if (delta < 0) return;
    const Kind other = ka == Kind::kRobot ? kb : ka;
    if (ka == Kind::kRobot && kb == Kind::kRobot) {
      ++world_.contacts_.robot_robot;
    } else if (other == Kind::kObstacle) {
      ++world_.contacts_.robot_obstacle;
    } else if (other == Kind::kObject) {
      ++world_.contacts_.robot_object;
    }
  }

  SimWorld& world_;
};

SimWorld::SimWorld(const config::ScenarioConfig& scenario)
    : world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))),
      recorder_(std::make_unique<ContactRecorder>(*this)),
      physics_step_(scenario.run.physics_step) {
  if (!(physics_step_ > 0.0)) throw std::invalid_argument("sim: run.physics_step_s must be > 0");
  world_->SetContactListener(recorder_.get());
  b2BodyDef ground_def;
  ground_ = world_->CreateBody(&ground_def);

  for (size_t i = 0; i < scenario.robots.size(); ++i) {
    const config::RobotConfig& robot = scenario.robots[i];
    auto truck = std::make_unique<TruckBody>();
    const controllers::TruckLimits limits = controllers::TruckLimitsFromConfig(robot.truck);
    controllers::ValidateTruckLimits(limits);
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position = Vec(robot.start.x, robot.start.y);
    def.angle = static_cast<float>(robot.start.theta);
    def.bullet = true;  // continuous collision against walls at any speed
    truck->body = world_->CreateBody(&def);
    b2PolygonShape chassis;
    chassis.SetAsBox(static_cast<float>(robot.truck.length / 2), static_cast<float>(robot.truck.width / 2));
    b2FixtureDef fixture;
    fixture.shape = &chassis;
    fixture.density = static_cast<float>(robot.truck.mass / (robot.truck.length * robot.truck.width));
    fixture.friction = 0.3f;
    fixture.userData.pointer = Tag(Kind::kRobot, i);
    truck->body->CreateFixture(&fixture);
    truck->drive = std::make_unique<TruckDrive>(limits, truck->body->GetMass(), truck->body->GetInertia(),
                                                robot.truck.length / 2, physics_step_);
    trucks_.push_back(std::move(truck));
  }

  for (size_t i = 0; i < scenario.obstacles.size(); ++i) {
    const config::ObstacleConfig& o = scenario.obstacles[i];
    b2BodyDef def;  // static
    b2Body* body = world_->CreateBody(&def);
    b2FixtureDef fixture;
    fixture.friction = 0.3f;
    fixture.userData.pointer = Tag(Kind::kObstacle, i);
    b2PolygonShape polygon;
    b2CircleShape disc;
    switch (o.type) {
      case config::ObstacleType::kBox:
        polygon.SetAsBox(static_cast<float>(o.length / 2), static_cast<float>(o.width / 2), Vec(o.x, o.y),
                         static_cast<float>(o.theta));
        fixture.shape = &polygon;
        break;
      case config::ObstacleType::kPolygon: {
        // b2PolygonShape::Set asserts (aborts) on what it cannot hull: check
        // here what the config validator promised, so bad input is an error.
        std::vector<b2Vec2> points;
        for (const auto& v : o.vertices) points.push_back(Vec(v[0], v[1]));
        double twice_area = 0.0;
        bool welded = false;
        for (size_t a = 0; a < points.size(); ++a) {
          const b2Vec2& p = points[a];
          const b2Vec2& q = points[(a + 1) % points.size()];
          twice_area += static_cast<double>(p.x * q.y - q.x * p.y);
          for (size_t b = a + 1; b < points.size(); ++b) {
            welded = welded || b2DistanceSquared(points[a], points[b]) < 4.0f * b2_linearSlop * b2_linearSlop;
          }
        }
        if (points.size() < 3 || points.size() > b2_maxPolygonVertices || welded ||
            std::abs(twice_area) < 1e-6) {
          throw std::invalid_argument("sim: obstacle " + std::to_string(i) +
                                      ": Box2D cannot build this polygon (convex, 3..8 distinct vertices)");
        }
        polygon.Set(points.data(), static_cast<int32>(points.size()));
        fixture.shape = &polygon;
        break;
      }
      case config::ObstacleType::kDisc:
        disc.m_p = Vec(o.x, o.y);
        disc.m_radius = static_cast<float>(o.radius);
        fixture.shape = &disc;
        break;
      case config::ObstacleType::kWall: {
        const double dx = o.to[0] - o.from[0], dy = o.to[1] - o.from[1];
        const double length = std::hypot(dx, dy);
        if (!(length > 0.0)) throw std::invalid_argument("sim: obstacle " + std::to_string(i) + ": wall of length 0");
        polygon.SetAsBox(static_cast<float>(length / 2), static_cast<float>(o.thickness / 2),
                         Vec((o.from[0] + o.to[0]) / 2, (o.from[1] + o.to[1]) / 2),
                         static_cast<float>(std::atan2(dy, dx)));
        fixture.shape = &polygon;
        break;
      }
    }
    body->CreateFixture(&fixture);
  }

  for (size_t i = 0; i < scenario.objects.size(); ++i) {
    const config::ObjectConfig& o = scenario.objects[i];
    auto object = std::make_unique<ObjectBody>();
    object->touching_by_truck.assign(trucks_.size(), 0);
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position = Vec(o.x, o.y);
    def.angle = static_cast<float>(o.theta);
    object->body = world_->CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(o.length / 2), static_cast<float>(o.width / 2));
    b2FixtureDef fixture;
    fixture.shape = &box;
    fixture.density = static_cast<float>(o.mass / (o.length * o.width));
    fixture.friction = 0.3f;
    fixture.userData.pointer = Tag(Kind::kObject, i);
    object->body->CreateFixture(&fixture);
    // Floor friction: the ground holds the box back with at most μ m g.
    b2FrictionJointDef friction;
    friction.Initialize(ground_, object->body, object->body->GetWorldCenter());
    const double normal = o.friction * o.mass * kGravity;
    friction.maxForce = static_cast<float>(normal);
    friction.maxTorque = static_cast<float>(normal * MeanRadius(o.length, o.width));
    world_->CreateJoint(&friction);
    objects_.push_back(std::move(object));
  }
}

SimWorld::~SimWorld() = default;

void SimWorld::SetCommand(int robot, const controllers::VelocityCommand& command) {
  TruckBody& truck = *trucks_.at(static_cast<size_t>(robot - 1));
  truck.drive->SetCommand(command);
  // A body Box2D has put to sleep is woken by the first impulse of a new
  // drive command (Drive); a stop leaves it asleep.
}

const controllers::VelocityCommand& SimWorld::command(int robot) const {
  return trucks_.at(static_cast<size_t>(robot - 1))->drive->command();
}

const controllers::TruckLimits& SimWorld::limits(int robot) const {
  return trucks_.at(static_cast<size_t>(robot - 1))->drive->limits();
}

void SimWorld::SetRestrained(int robot, bool restrained) {
  TruckBody& truck = *trucks_.at(static_cast<size_t>(robot - 1));
  if (truck.restrained == restrained) return;
  truck.restrained = restrained;
  truck.body->SetType(restrained ? b2_kinematicBody : b2_dynamicBody);
  truck.body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
  truck.body->SetAngularVelocity(0.0f);
}

void SimWorld::Drive(TruckBody& truck) {
  b2Body& body = *truck.body;
  if (truck.restrained) {
    body.SetLinearVelocity(b2Vec2(0.0f, 0.0f));
    body.SetAngularVelocity(0.0f);
    return;
  }
  // A stopped truck Box2D has put to sleep stays asleep: no impulse, no
  // island to solve, until a command or a contact wakes it.
  if (truck.drive->Idle() && !body.IsAwake()) return;
  // The body's rotation as Box2D keeps it (cos, sin of its angle): no libm
  // call per truck per step.
  const b2Rot& rotation = body.GetTransform().q;
  const double cos_theta = rotation.c, sin_theta = rotation.s;
  const b2Vec2& velocity = body.GetLinearVelocity();
  const double vx = velocity.x, vy = velocity.y;
  const DriveImpulse impulse = truck.drive->Impulse(vx * cos_theta + vy * sin_theta, -vx * sin_theta + vy * cos_theta,
                                                    body.GetAngularVelocity());
  body.ApplyLinearImpulseToCenter(Vec(impulse.forward * cos_theta - impulse.lateral * sin_theta,
                                      impulse.forward * sin_theta + impulse.lateral * cos_theta),
                                  true);
  body.ApplyAngularImpulse(static_cast<float>(impulse.angular), true);
}

void SimWorld::PhysicsStep() {
  for (auto& truck : trucks_) Drive(*truck);
  constexpr int32 kVelocityIterations = 8;
  constexpr int32 kPositionIterations = 3;
  world_->Step(static_cast<float>(physics_step_), kVelocityIterations, kPositionIterations);
  ++steps_;
}

void SimWorld::Step(double duration) {
  if (!(duration >= 0.0)) throw std::invalid_argument("sim: Step duration must be >= 0");
  const auto n = static_cast<int64_t>(std::llround(duration / physics_step_));
  for (int64_t k = 0; k < n; ++k) PhysicsStep();
}

TruckState SimWorld::Truck(int robot) const {
  const TruckBody& truck = *trucks_.at(static_cast<size_t>(robot - 1));
  const b2Body& body = *truck.body;
  TruckState state;
  state.pose = {body.GetPosition().x, body.GetPosition().y, body.GetAngle()};
  const double theta = body.GetAngle();
  const double vx = body.GetLinearVelocity().x, vy = body.GetLinearVelocity().y;
  state.speed = vx * std::cos(theta) + vy * std::sin(theta);
  state.lateral_speed = -vx * std::sin(theta) + vy * std::cos(theta);
  state.angular_velocity = body.GetAngularVelocity();
  state.restrained = truck.restrained;
  state.in_contact = truck.touching > 0;
  return state;
}

ObjectState SimWorld::Object(int index) const {
  const ObjectBody& object = *objects_.at(static_cast<size_t>(index));
  const b2Body& body = *object.body;
  ObjectState state;
  state.pose = {body.GetPosition().x, body.GetPosition().y, body.GetAngle()};
  state.speed = body.GetLinearVelocity().Length();
  state.in_contact = object.touching > 0;
  for (size_t i = 0; i < object.touching_by_truck.size(); ++i) {
    if (object.touching_by_truck[i] > 0) state.contact_robots.push_back(static_cast<int>(i) + 1);
  }
  return state;
}

}  // namespace omniform::sim

// Box2D's profiling clock, a no-op for the whole process (sim_world.h says
// why). The packaged libbox2d calls these through its PLT, so these
// definitions are the ones it runs; b2World::GetProfile() then reads zeros.
b2Timer::b2Timer() : m_start_sec(0), m_start_usec(0) {}
void b2Timer::Reset() {}
float b2Timer::GetMilliseconds() const { return 0.0f; }
