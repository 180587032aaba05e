#include "ama/sim/simulation.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <utility>

#include "ama/sim/battery.hpp"
#include "ama/sim/camera.hpp"
#include "ama/sim/flight_controller.hpp"
#include "ama/sim/wind.hpp"

namespace ama::sim {
namespace {

using vehicle::CommandKind;
using vehicle::NotificationKind;

constexpr double kGravity = 9.80665;   // [m/s^2]
constexpr double kAirDensity = 1.225;  // [kg/m^3]

btVector3 bt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

struct VehicleRuntime {
  VehicleRuntime(std::string vid, const Airframe& a, const Eigen::Vector3d& home_point)
      : id(std::move(vid)), airframe(a), fc(a.model, a.fc), battery(a.battery), home(home_point) {}
  std::string id;
  Airframe airframe;
  FlightController fc;
  Battery battery;
  Eigen::Vector3d home;
  std::unique_ptr<btBoxShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  Eigen::Matrix<double, 3, kMotorCount> rotor_positions;
  std::array<double, kMotorCount> omega{};
  std::deque<vehicle::VehicleCommand> pending;
  bool heartbeat_pending = false;
  std::vector<vehicle::VehicleNotification> notifications;
  double gimbal_pitch = 0.0;
  double gimbal_target = 0.0;
  std::optional<vehicle::CommandId> gimbal_command;
  std::vector<std::size_t> held_payloads;  // indices into Impl::objects, in the order picked
  double next_frame_time = 0.0;
  std::optional<vehicle::CameraFrame> frame;
  bool contact = true;
  double power = 0.0;
  double extra_mass = 0.0;
};

}  // namespace

struct Simulation::Impl {
  WorldSpec world;
  SimulationOptions options;
  double dt;
  Wind wind;
  std::vector<WorldObject> objects;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld dynamics{&dispatcher, &broadphase, &solver, &collision_config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btBoxShape>> obstacle_shapes;
  std::vector<std::unique_ptr<btRigidBody>> obstacle_bodies;
  std::vector<std::unique_ptr<VehicleRuntime>> vehicles;
  mutable std::unique_ptr<WorldRenderer> renderer;

  Impl(WorldSpec w, SimulationOptions o)
      : world(std::move(w)), options(o), dt(1.0 / o.physics_rate), wind(world.wind, o.seed), objects(world.objects) {
    dynamics.setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravity)));
    btRigidBody::btRigidBodyConstructionInfo gi(0, nullptr, &ground_shape);
    gi.m_friction = 0.8F;
    gi.m_restitution = 0.0F;
    ground = std::make_unique<btRigidBody>(gi);
    dynamics.addRigidBody(ground.get());
    for (const auto& obj : objects) {
      if (obj.kind != ObjectKind::obstacle) continue;
      auto shape = std::make_unique<btBoxShape>(bt(0.5 * obj.size));
      btRigidBody::btRigidBodyConstructionInfo oi(0, nullptr, shape.get());
      oi.m_startWorldTransform.setOrigin(bt(obj.position + Eigen::Vector3d(0, 0, 0.5 * obj.size.z())));
      auto body = std::make_unique<btRigidBody>(oi);
      dynamics.addRigidBody(body.get());
      obstacle_shapes.push_back(std::move(shape));
      obstacle_bodies.push_back(std::move(body));
    }
  }

  ~Impl() {
    for (auto& v : vehicles) dynamics.removeRigidBody(v->body.get());
    for (auto& b : obstacle_bodies) dynamics.removeRigidBody(b.get());
    dynamics.removeRigidBody(ground.get());
  }

  const WorldRenderer& get_renderer() const {
    if (!renderer) renderer = std::make_unique<WorldRenderer>(world);
    renderer->objects() = objects;
    return *renderer;
  }

  static FcInput input_of(const VehicleRuntime& v, double time) {
    const btTransform& tr = v.body->getCenterOfMassTransform();
    const btQuaternion q = tr.getRotation();
    FcInput in;
    in.time = time;
    in.position = eig(tr.getOrigin());
    in.velocity = eig(v.body->getLinearVelocity());
    in.attitude = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
    in.body_rates = in.attitude.conjugate() * eig(v.body->getAngularVelocity());
    in.battery_pct = v.battery.remaining_pct();
    return in;
  }

  PinholeCamera camera_of(const VehicleRuntime& v, int width, int height) const {
    const FcInput in = input_of(v, 0.0);
    return PinholeCamera(width, height, v.airframe.camera.horizontal_fov,
                         in.position - Eigen::Vector3d(0, 0, 0.5 * v.airframe.body_size.z()), yaw_of(in.attitude),
                         v.gimbal_pitch);
  }

  double held_mass(const VehicleRuntime& v) const {
    double m = 0.0;
    for (const std::size_t i : v.held_payloads) m += objects[i].mass;
    return m;
  }

  void set_extra_mass(VehicleRuntime& v, double extra) {
    v.extra_mass = extra;
    const double m = v.airframe.model.mass + extra;
    const Eigen::Vector3d inertia = v.airframe.model.inertia * (m / v.airframe.model.mass);
    v.body->setMassProps(static_cast<btScalar>(m), bt(inertia));
    v.body->updateInertiaTensor();
  }

  void handle_vehicle_command(VehicleRuntime& v, const vehicle::VehicleCommand& c, const FcInput& in) {
    const auto note = [&](NotificationKind k, std::string reason) {
      v.notifications.push_back({in.time, k, c.id, std::move(reason)});
    };
    switch (c.kind) {
      case CommandKind::set_gimbal_pitch: {
        if (!std::isfinite(c.gimbal_pitch)) return note(NotificationKind::rejected, "pitch not finite");
        if (v.gimbal_command)
          v.notifications.push_back({in.time, NotificationKind::aborted, *v.gimbal_command, "superseded"});
        v.gimbal_target = std::clamp(c.gimbal_pitch, -0.5 * std::numbers::pi, 0.5236);
        v.gimbal_command = c.id;
        return note(NotificationKind::accepted, "");
      }
      case CommandKind::gripper_grab: {
        if (v.held_payloads.size() >= v.airframe.payload_capacity)
          return note(NotificationKind::rejected,
                      v.airframe.payload_capacity == 1
                          ? std::string("already holding a payload")
                          : "already holding " + std::to_string(v.held_payloads.size()) + " payloads (the capacity)");
        const double reach = v.airframe.grab_reach;
        // The nearest free payload (of the type asked for) within reach below the body.
        std::optional<std::size_t> best;
        double best_distance = 0.0;
        for (std::size_t i = 0; i < objects.size(); ++i) {
          const auto& o = objects[i];
          if (o.kind != ObjectKind::payload) continue;
          if (!c.payload.empty() && o.type != c.payload) continue;
          bool held_elsewhere = false;
          for (const auto& other : vehicles)
            held_elsewhere |=
                std::find(other->held_payloads.begin(), other->held_payloads.end(), i) != other->held_payloads.end();
          if (held_elsewhere) continue;
          const Eigen::Vector3d d = in.position - (o.position + Eigen::Vector3d(0, 0, o.size.z()));
          if (d.head<2>().norm() <= std::max(0.5, 0.5 * reach) && d.z() >= -0.2 && d.z() <= reach &&
              (!best || d.norm() < best_distance)) {
            best = i;
            best_distance = d.norm();
          }
        }
        if (best) {
          v.held_payloads.push_back(*best);
          set_extra_mass(v, held_mass(v));
          note(NotificationKind::accepted, "");
          return note(NotificationKind::completed, "grabbed " + objects[*best].id);
        }
        return note(NotificationKind::rejected, c.payload.empty()
                                                    ? std::string("no payload within reach")
                                                    : "no payload of type '" + c.payload + "' within reach");
      }
      case CommandKind::gripper_release: {
        if (v.held_payloads.empty()) return note(NotificationKind::rejected, "not holding a payload");
        auto it = v.held_payloads.end() - 1;
        if (!c.payload.empty()) {
          it = std::find_if(v.held_payloads.begin(), v.held_payloads.end(),
                            [&](std::size_t i) { return objects[i].type == c.payload; });
          if (it == v.held_payloads.end())
            return note(NotificationKind::rejected, "not holding a payload of type '" + c.payload + "'");
        }
        auto& o = objects[*it];
        o.position = Eigen::Vector3d(in.position.x(), in.position.y(), 0.0);
        v.held_payloads.erase(it);
        set_extra_mass(v, held_mass(v));
        note(NotificationKind::accepted, "");
        return note(NotificationKind::completed, "released " + o.id);
      }
      default:
        v.fc.handle(c, in);
    }
  }

  void step_vehicle(VehicleRuntime& v, double time, const Eigen::Vector3d& wind_velocity) {
    const FcInput in = input_of(v, time);
    if (v.heartbeat_pending) {
      v.fc.heartbeat(time);
      v.heartbeat_pending = false;
    }
    while (!v.pending.empty()) {
      handle_vehicle_command(v, v.pending.front(), in);
      v.pending.pop_front();
    }
    const FcOutput out = v.fc.update(in, dt);
    for (auto& n : v.fc.take_notifications()) v.notifications.push_back(std::move(n));

    // Gimbal servo.
    const double gstep = v.airframe.camera.gimbal_rate * dt;
    v.gimbal_pitch += std::clamp(v.gimbal_target - v.gimbal_pitch, -gstep, gstep);
    if (v.gimbal_command && std::abs(v.gimbal_target - v.gimbal_pitch) < 1e-9) {
      v.notifications.push_back({time, NotificationKind::completed, *v.gimbal_command, "reached"});
      v.gimbal_command.reset();
    }

    // Motors: first-order lag on speed.
    const Airframe& a = v.airframe;
    const double alpha = 1.0 - std::exp(-dt / a.motor_time_constant);
    const double height = in.position.z();
    double ge = 1.0;
    if (a.ground_effect && height > 0.0) {
      const double r = a.rotor_radius / (4.0 * height);
      ge = r < 0.5 ? std::min(1.0 / (1.0 - r * r), 1.3) : 1.3;
    }
    const double rotor_area = std::numbers::pi * a.rotor_radius * a.rotor_radius;
    const double induced = 1.0 / std::sqrt(2.0 * kAirDensity * rotor_area);
    Eigen::Vector3d thrust_body = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();
    double rotor_power = 0.0;
    const bool has_charge = v.battery.remaining_pct() > 0.0;
    for (int i = 0; i < kMotorCount; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double target = out.motors_on && has_charge ? out.omega[k] : 0.0;
      v.omega[k] += (target - v.omega[k]) * alpha;
      if (target == 0.0 && v.omega[k] < 1e-3) v.omega[k] = 0.0;  // no denormals while spinning down
      const double w2 = v.omega[k] * v.omega[k];
      const double t = a.model.kf * w2;
      thrust_body.z() += t * ge;
      torque_body += v.rotor_positions.col(i).cross(Eigen::Vector3d(0, 0, t * ge));
      torque_body.z() += -motor_spin(i) * a.model.km * w2;
      rotor_power += std::pow(t, 1.5) * induced;
    }
    const Eigen::Quaterniond& q = in.attitude;
    const Eigen::Vector3d v_rel = in.velocity - wind_velocity;
    const Eigen::Vector3d drag = -a.drag_linear * v_rel - 0.5 * kAirDensity * a.drag_area * v_rel.norm() * v_rel;
    const Eigen::Vector3d force = q * thrust_body + drag;
    const Eigen::Vector3d torque = q * (torque_body - a.angular_drag * in.body_rates);
    v.body->applyCentralForce(bt(force));
    v.body->applyTorque(bt(torque));

    v.power = (out.motors_on ? rotor_power / a.battery.propulsion_efficiency : 0.0) + a.battery.avionics_power;
    v.battery.draw(v.power, dt);
  }

  void after_step(VehicleRuntime& v, double time) {
    v.contact = false;
    const int manifolds = dispatcher.getNumManifolds();
    for (int i = 0; i < manifolds && !v.contact; ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      if (m->getNumContacts() == 0) continue;
      if (m->getBody0() == v.body.get() || m->getBody1() == v.body.get()) {
        for (int c = 0; c < m->getNumContacts(); ++c) v.contact |= m->getContactPoint(c).getDistance() < 0.01F;
      }
    }
    if (!v.held_payloads.empty()) {
      const FcInput in = input_of(v, time);
      double below = 0.5 * v.airframe.body_size.z();
      for (const std::size_t i : v.held_payloads) {  // hung one under the other
        auto& o = objects[i];
        below += o.size.z();
        o.position = in.position - Eigen::Vector3d(0, 0, below);
      }
    }
    if (options.cameras && v.airframe.camera.enabled && time + 1e-9 >= v.next_frame_time) {
      v.next_frame_time += 1.0 / v.airframe.camera.rate;
      const PinholeCamera cam = camera_of(v, v.airframe.camera.width, v.airframe.camera.height);
      const FcInput in = input_of(v, time);
      v.frame = to_frame(get_renderer().render(cam), time, cam, yaw_of(in.attitude), v.gimbal_pitch);
    }
  }
};

Simulation::Simulation(WorldSpec world, SimulationOptions options)
    : impl_(std::make_unique<Impl>(std::move(world), options)) {
  for (const auto& spec : impl_->world.vehicles) {
    auto a = load_airframe(spec.airframe);
    if (!a) {
      load_errors_.push_back(spec.id + ": " + a.reason());
      continue;
    }
    add_vehicle(spec, a.value());
  }
}

Simulation::~Simulation() = default;

std::size_t Simulation::add_vehicle(const VehicleSpec& spec, const Airframe& airframe) {
  auto v = std::make_unique<VehicleRuntime>(spec.id, airframe, spec.home);
  const Eigen::Vector3d half = 0.5 * airframe.body_size;
  v->shape = std::make_unique<btBoxShape>(bt(half));
  v->shape->setMargin(static_cast<btScalar>(std::min(0.004, 0.2 * half.minCoeff())));
  btTransform start;
  start.setIdentity();
  start.setOrigin(bt(spec.home + Eigen::Vector3d(0, 0, half.z())));
  start.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(spec.yaw)));
  v->motion = std::make_unique<btDefaultMotionState>(start);
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(airframe.model.mass), v->motion.get(),
                                                v->shape.get(), bt(airframe.model.inertia));
  info.m_friction = 0.8F;
  info.m_restitution = 0.0F;
  info.m_linearDamping = 0.0F;
  info.m_angularDamping = 0.0F;
  v->body = std::make_unique<btRigidBody>(info);
  v->body->setActivationState(DISABLE_DEACTIVATION);
  v->body->setFlags(v->body->getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  impl_->dynamics.addRigidBody(v->body.get());
  v->rotor_positions = motor_positions(airframe.model.arm_length);
  v->gimbal_pitch = v->gimbal_target = airframe.camera.initial_pitch;
  v->next_frame_time = time();
  v->fc.set_home(spec.home + Eigen::Vector3d(0, 0, half.z()));
  impl_->vehicles.push_back(std::move(v));
  return impl_->vehicles.size() - 1;
}

void Simulation::step() {
  Impl& s = *impl_;
  const double t = time();
  s.wind.step(s.dt);
  const Eigen::Vector3d w = s.wind.velocity();
  for (auto& v : s.vehicles) s.step_vehicle(*v, t, w);
  s.dynamics.stepSimulation(static_cast<btScalar>(s.dt), 0, static_cast<btScalar>(s.dt));
  ++steps_;
  const double t_after = time();
  for (auto& v : s.vehicles) s.after_step(*v, t_after);
}

void Simulation::advance_to(double t) {
  const auto target = static_cast<std::uint64_t>(std::floor(t * impl_->options.physics_rate + 1e-6));
  while (steps_ < target) step();
}

double Simulation::time() const { return static_cast<double>(steps_) * impl_->dt; }
double Simulation::step_size() const { return impl_->dt; }
std::size_t Simulation::vehicle_count() const { return impl_->vehicles.size(); }

std::optional<std::size_t> Simulation::find_vehicle(const std::string& id) const {
  for (std::size_t i = 0; i < impl_->vehicles.size(); ++i)
    if (impl_->vehicles[i]->id == id) return i;
  return std::nullopt;
}

const std::string& Simulation::vehicle_id(std::size_t v) const { return impl_->vehicles.at(v)->id; }
const Airframe& Simulation::airframe(std::size_t v) const { return impl_->vehicles.at(v)->airframe; }

void Simulation::send(std::size_t v, const vehicle::VehicleCommand& command) {
  impl_->vehicles.at(v)->pending.push_back(command);
}

void Simulation::heartbeat(std::size_t v) { impl_->vehicles.at(v)->heartbeat_pending = true; }

vehicle::VehicleState Simulation::state(std::size_t v) const {
  const VehicleRuntime& r = *impl_->vehicles.at(v);
  const FcInput in = Impl::input_of(r, time());
  vehicle::VehicleState s;
  s.time = time();
  s.position = {in.position.x(), in.position.y(), in.position.z()};
  s.velocity = {in.velocity.x(), in.velocity.y(), in.velocity.z()};
  s.attitude = {in.attitude.w(), in.attitude.x(), in.attitude.y(), in.attitude.z()};
  s.yaw = yaw_of(in.attitude);
  s.battery_pct = r.battery.remaining_pct();
  s.battery_voltage = r.battery.voltage();
  s.mode = r.fc.mode();
  s.armed = r.fc.armed();
  s.landed = r.fc.landed();
  s.payload_held = !r.held_payloads.empty();
  s.gimbal_pitch = r.gimbal_pitch;
  s.home = {r.fc.home().x(), r.fc.home().y(), r.fc.home().z()};
  return s;
}

VehicleTruth Simulation::truth(std::size_t v) const {
  const VehicleRuntime& r = *impl_->vehicles.at(v);
  const FcInput in = Impl::input_of(r, time());
  VehicleTruth t;
  t.position = in.position;
  t.velocity = in.velocity;
  t.attitude = in.attitude;
  t.body_rates = in.body_rates;
  t.motor_omega = r.omega;
  t.ground_contact = r.contact;
  t.battery_current = r.battery.current();
  t.power = r.power;
  return t;
}

std::vector<vehicle::VehicleNotification> Simulation::take_notifications(std::size_t v) {
  return std::exchange(impl_->vehicles.at(v)->notifications, {});
}

std::optional<vehicle::CameraFrame> Simulation::take_frame(std::size_t v) {
  return std::exchange(impl_->vehicles.at(v)->frame, std::nullopt);
}

vehicle::CameraFrame Simulation::render_now(std::size_t v) const {
  const VehicleRuntime& r = *impl_->vehicles.at(v);
  const PinholeCamera cam = impl_->camera_of(r, r.airframe.camera.width, r.airframe.camera.height);
  const FcInput in = Impl::input_of(r, time());
  return to_frame(impl_->get_renderer().render(cam), time(), cam, yaw_of(in.attitude), r.gimbal_pitch);
}

void Simulation::set_consumption_factor(std::size_t v, double factor) {
  impl_->vehicles.at(v)->battery.set_consumption_factor(factor);
}
void Simulation::set_battery_pct(std::size_t v, double pct) { impl_->vehicles.at(v)->battery.set_remaining_pct(pct); }
Eigen::Vector3d Simulation::wind() const { return impl_->wind.velocity(); }
const WorldSpec& Simulation::world() const { return impl_->world; }
const std::vector<WorldObject>& Simulation::objects() const { return impl_->objects; }

}  // namespace ama::sim
