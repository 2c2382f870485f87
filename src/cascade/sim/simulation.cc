#include "cascade/sim/simulation.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace cascade::sim {
namespace {

// Smallest height above the terrain of a geom's candidate lowest points (sphere centre,
// capsule ends, box corners; minus the radius), for placing feet. Measured against the
// terrain under each point, so that on a slope the uphill end counts too.
double GapToTerrain(const mjModel* m, const mjData* d, int g, const TerrainHeight& terrain) {
  const double* p = d->geom_xpos + 3 * g;
  const double* R = d->geom_xmat + 9 * g;
  const double* s = m->geom_size + 3 * g;
  double best = INFINITY;
  auto consider = [&](double lx, double ly, double lz, double radius) {
    const double wx = p[0] + R[0] * lx + R[1] * ly + R[2] * lz;
    const double wy = p[1] + R[3] * lx + R[4] * ly + R[5] * lz;
    const double wz = p[2] + R[6] * lx + R[7] * ly + R[8] * lz - radius;
    best = std::min(best, wz - terrain(wx, wy));
  };
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: consider(0, 0, 0, s[0]); break;
    case mjGEOM_CAPSULE: consider(0, 0, s[1], s[0]); consider(0, 0, -s[1], s[0]); break;
    default:
      for (int i = 0; i < 8; ++i) {
        consider(i & 1 ? s[0] : -s[0], i & 2 ? s[1] : -s[1], i & 4 ? s[2] : -s[2], 0);
      }
  }
  return best;
}

// MuJoCo's filter: two geoms may touch when one's contype shares a bit with the other's
// conaffinity.
bool CanTouch(const mjModel* m, int a, int b) {
  return (m->geom_contype[a] & m->geom_conaffinity[b]) != 0 || (m->geom_contype[b] & m->geom_conaffinity[a]) != 0;
}

std::string GeomName(const mjModel* m, int g) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  return name && *name ? fmt::format("'{}'", name) : fmt::format("#{} (unnamed)", g);
}

// robot.drop_world_geoms: those static world geoms (a vendor's floor) neither collide nor show.
void DropWorldGeoms(const std::vector<std::string>& names, mjModel* m) {
  if (names.empty()) return;
  const bool all = std::find(names.begin(), names.end(), "*") != names.end();
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != 0) continue;
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    const std::string text = name ? name : "";
    if (text == kTerrainGeom) continue;
    if (all || std::find(names.begin(), names.end(), text) != names.end()) {
      m->geom_contype[g] = 0;
      m->geom_conaffinity[g] = 0;
      m->geom_rgba[4 * g + 3] = 0;
      m->geom_matid[g] = -1;  // Nor a material's reflection.
    }
  }
}

// The feet must reach cascade's terrain, and nothing else of the world may stand in for it
// (a vendor's floor would silently replace every slope and rough ground).
bool CheckFootContacts(const mjModel* m, const robot::RobotIndex& index, const robot::RobotAsset& robot,
                       std::string* error) {
  const int terrain = mj_name2id(m, mjOBJ_GEOM, kTerrainGeom);
  if (terrain < 0) return true;
  for (const robot::Side side : {robot::kLeft, robot::kRight}) {
    for (const int foot : index.side[side].foot_geoms) {
      if (CanTouch(m, foot, terrain)) continue;
      *error = fmt::format("{}: joints.{}.foot_geoms: geom {} (contype {}, conaffinity {}) can never touch cascade's "
                           "terrain (contype {}, conaffinity {}): MuJoCo lets two geoms touch when one's contype "
                           "shares a bit with the other's conaffinity; give the foot an odd conaffinity (e.g. "
                           "conaffinity=\"1\") in {}",
                           robot.description_path, side == robot::kLeft ? "left" : "right", GeomName(m, foot),
                           m->geom_contype[foot], m->geom_conaffinity[foot], m->geom_contype[terrain],
                           m->geom_conaffinity[terrain], robot.model_path);
      return false;
    }
  }
  for (int g = 0; g < m->ngeom; ++g) {
    if (g == terrain || m->geom_bodyid[g] != 0) continue;
    for (const robot::Side side : {robot::kLeft, robot::kRight}) {
      for (const int foot : index.side[side].foot_geoms) {
        if (!CanTouch(m, foot, g)) continue;
        *error = fmt::format("{}: world geom {} (contype {}, conaffinity {}) can touch the foot {}: every experiment "
                             "builds its own ground (the geom 'terrain'), and a floor of the model's would stand in "
                             "for its slopes and bumps; remove the geom from the model, give it contype=\"0\" "
                             "conaffinity=\"0\"",
                             robot.model_path, GeomName(m, g), m->geom_contype[g], m->geom_conaffinity[g],
                             GeomName(m, foot));
        if (const char* name = mj_id2name(m, mjOBJ_GEOM, g); name && *name) {
          *error += fmt::format(", or leave it out with robot.drop_world_geoms = [\"{}\"] in {}", name,
                                robot.description_path);
        } else {
          *error += fmt::format(", or leave every world geom out with robot.drop_world_geoms = [\"*\"] in {}",
                                robot.description_path);
        }
        return false;
      }
    }
  }
  return true;
}

}  // namespace

std::unique_ptr<World> World::Create(const robot::RobotAsset& robot, const TerrainSpec& terrain,
                                     std::string* error) {
  std::string scene;
  if (!AddTerrainToXml(robot.model_xml, terrain, &scene, error)) {
    *error = robot.model_path + ": " + *error;
    return nullptr;
  }
  mj::LoadResult loaded = mj::LoadXmlString(scene, robot.model_path);
  if (!loaded.model) {
    *error = loaded.error;
    return nullptr;
  }
  DropWorldGeoms(robot.description.drop_world_geoms, loaded.model.get());
  std::unique_ptr<World> world(new World(terrain));
  world->height_.FillModel(loaded.model.get());
  if (!robot::ResolveIndex(robot.description, loaded.model.get(), robot.description_path, &world->index_,
                           error) ||
      !CheckFootContacts(loaded.model.get(), world->index_, robot, error)) {
    return nullptr;
  }
  world->model_ = std::move(loaded.model);
  world->description_ = robot.description;
  return world;
}

Simulation::Simulation(const World& world, const SimOptions& options)
    : world_(world), options_(options), noise_rng_(options.noise_seed) {
  const bool randomized = options.mass_scale_min != 1 || options.mass_scale_max != 1 ||
                          options.com_scale_min != 1 || options.com_scale_max != 1;
  const bool mismatched = options.mass_scale != 1 || options.com_scale != 1 || options.friction_scale != 1;
  if (randomized || mismatched) {
    own_model_.reset(mj_copyModel(nullptr, world.model()));
    model_ = own_model_.get();
  } else {
    model_ = const_cast<mjModel*>(world.model());  // Never written unless own_model_ is set.
  }
  if (mismatched) {
    mjModel* m = own_model_.get();
    for (int b = 1; b < m->nbody; ++b) {
      m->body_mass[b] *= options.mass_scale;
      for (int i = 0; i < 3; ++i) m->body_inertia[3 * b + i] *= options.mass_scale;
      for (int i = 0; i < 3; ++i) m->body_ipos[3 * b + i] *= options.com_scale;
    }
    for (int g = 0; g < m->ngeom; ++g) m->geom_friction[3 * g] *= options.friction_scale;
  }
  push_body_ = world.index().base_body;
  data_ = mj::MakeData(model_);
  // The nominal model of this simulation is the mismatched one: randomization and
  // RestoreNominal work around it.
  const int nb = model_->nbody;
  nominal_mass_.assign(model_->body_mass, model_->body_mass + nb);
  nominal_inertia_.assign(model_->body_inertia, model_->body_inertia + 3 * nb);
  nominal_ipos_.assign(model_->body_ipos, model_->body_ipos + 3 * nb);
  delay_line_.assign(static_cast<size_t>(options.torque_delay_steps + 1) * model_->nu, 0.0);
  meas_.qpos.assign(model_->nq, 0);
  meas_.qvel.assign(model_->nv, 0);
  ResetToStand();
}

void Simulation::ResetToStand(double x, double y, double yaw) {
  const mjModel* m = model_;
  mjData* d = data_.get();
  mj_resetDataKeyframe(m, d, index().stand_key);
  // Move the base: a free joint takes x, y and the heading; planar roots take their slides.
  const int base = index().base_body;
  for (int j = m->body_jntadr[base]; j >= 0 && j < m->body_jntadr[base] + m->body_jntnum[base]; ++j) {
    double* q = d->qpos + m->jnt_qposadr[j];
    const double* axis = m->jnt_axis + 3 * j;
    if (m->jnt_type[j] == mjJNT_FREE) {
      q[0] += x;
      q[1] += y;
      double turn[4] = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)}, out[4];
      mju_mulQuat(out, turn, q + 3);
      mju_copy4(q + 3, out);
    } else if (m->jnt_type[j] == mjJNT_SLIDE) {
      q[0] += axis[0] * x + axis[1] * y;
    }
  }
  // Lower or raise the whole robot so its lowest foot point touches the terrain.
  mj_kinematics(m, d);
  double gap = INFINITY;
  for (const robot::SideIndex& s : index().side) {
    for (int g : s.foot_geoms) {
      gap = std::min(gap, GapToTerrain(m, d, g, world_.height()));
    }
  }
  const double keyframe_gap = 0;  // Touch exactly; contact softness gives a little sink.
  for (int j = m->body_jntadr[base]; j >= 0 && j < m->body_jntadr[base] + m->body_jntnum[base]; ++j) {
    double* q = d->qpos + m->jnt_qposadr[j];
    if (m->jnt_type[j] == mjJNT_FREE) {
      q[2] -= gap - keyframe_gap;
    } else if (m->jnt_type[j] == mjJNT_SLIDE && m->jnt_axis[3 * j + 2] > 0.5) {
      q[0] -= gap - keyframe_gap;
    }
  }
  std::fill(delay_line_.begin(), delay_line_.end(), 0.0);
  push_until_ = -1;
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  mj_forward(m, d);
}

void Simulation::Reset(const State& state) {
  mjData* d = data_.get();
  mj_resetData(model_, d);
  d->time = state.time;
  std::copy(state.qpos.begin(), state.qpos.end(), d->qpos);
  std::copy(state.qvel.begin(), state.qvel.end(), d->qvel);
  std::fill(delay_line_.begin(), delay_line_.end(), 0.0);
  push_until_ = -1;
  mj_forward(model_, d);
}

State Simulation::Save() const {
  const mjData* d = data_.get();
  return {d->time, std::vector<double>(d->qpos, d->qpos + model_->nq),
          std::vector<double>(d->qvel, d->qvel + model_->nv)};
}

void Simulation::Randomize(uint64_t seed) {
  if (!own_model_) return;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mass(options_.mass_scale_min, options_.mass_scale_max);
  std::uniform_real_distribution<double> com(options_.com_scale_min, options_.com_scale_max);
  mjModel* m = own_model_.get();
  for (int b = 1; b < m->nbody; ++b) {
    const double k = mass(rng);
    m->body_mass[b] = nominal_mass_[b] * k;
    for (int i = 0; i < 3; ++i) m->body_inertia[3 * b + i] = nominal_inertia_[3 * b + i] * k;
    for (int i = 0; i < 3; ++i) m->body_ipos[3 * b + i] = nominal_ipos_[3 * b + i] * com(rng);
  }
}

void Simulation::RestoreNominal() {
  if (!own_model_) return;
  mjModel* m = own_model_.get();
  std::copy(nominal_mass_.begin(), nominal_mass_.end(), m->body_mass);
  std::copy(nominal_inertia_.begin(), nominal_inertia_.end(), m->body_inertia);
  std::copy(nominal_ipos_.begin(), nominal_ipos_.end(), m->body_ipos);
}

void Simulation::SetTorques(const double* torques) {
  const int nu = model_->nu;
  const int slots = options_.torque_delay_steps + 1;
  double* slot = delay_line_.data() + static_cast<size_t>(delay_head_) * nu;
  for (int a = 0; a < nu; ++a) {
    const robot::ActuatorIndex& ai = index().actuators[a];
    slot[a] = std::clamp(torques[a], -ai.torque_limit, ai.torque_limit);
  }
  // The oldest entry is the one applied now.
  const int oldest = (delay_head_ + 1) % slots;
  const double* applied = delay_line_.data() + static_cast<size_t>(oldest) * nu;
  for (int a = 0; a < nu; ++a) data_->ctrl[a] = applied[a] / index().actuators[a].gear;
  delay_head_ = oldest;
}

void Simulation::Push(const Vec3& force, double duration, const Vec3& torque, int body) {
  // The previous push's body keeps no force when the new one acts elsewhere.
  for (int i = 0; i < 6; ++i) data_->xfrc_applied[6 * push_body_ + i] = 0;
  push_body_ = body >= 0 ? body : index().base_body;
  push_force_ = force;
  push_torque_ = torque;
  push_until_ = data_->time + duration;
}

Vec3 Simulation::push_force() const {
  return data_->time < push_until_ - 1e-12 ? push_force_ : Vec3{0, 0, 0};
}

void Simulation::Step() {
  mjData* d = data_.get();
  double* f = d->xfrc_applied + 6 * push_body_;
  if (d->time < push_until_ - 1e-12) {
    for (int i = 0; i < 3; ++i) {
      f[i] = push_force_[i];
      f[3 + i] = push_torque_[i];
    }
  } else {
    for (int i = 0; i < 6; ++i) f[i] = 0;
  }
  mj_step(model_, d);
}

bool Simulation::Unstable() const {
  const mjData* d = data_.get();
  if (d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
      d->warning[mjWARN_BADQPOS].number > 0) {
    return true;
  }
  for (int i = 0; i < model_->nq; ++i) {
    if (!std::isfinite(d->qpos[i])) return true;
  }
  for (int i = 0; i < model_->nv; ++i) {
    if (!std::isfinite(d->qvel[i])) return true;
  }
  return false;
}

std::string Simulation::InstabilityDescription() const {
  const mjData* d = data_.get();
  const std::pair<int, const char*> warnings[] = {
      {mjWARN_BADQPOS, "qpos"}, {mjWARN_BADQVEL, "qvel"}, {mjWARN_BADQACC, "qacc"}};
  for (const auto& [kind, name] : warnings) {
    if (d->warning[kind].number > 0) {
      return std::string("MuJoCo: bad ") + name + " (the simulation diverged and MuJoCo reset it)";
    }
  }
  return Unstable() ? "NaN or Inf in the state" : "";
}

const Measurements& Simulation::Measure() {
  const mjModel* m = model_;
  mjData* d = data_.get();
  Measurements& s = meas_;
  s.time = d->time;
  const int base = index().base_body;
  // Base pose and velocity (at the body frame origin; mj_objectVelocity gives [rot; lin]).
  for (int i = 0; i < 3; ++i) s.base_position[i] = d->xpos[3 * base + i];
  for (int i = 0; i < 9; ++i) s.base_rotation[i] = d->xmat[9 * base + i];
  double vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, base, vel, 0);
  s.rpy = RollPitchYaw(s.base_rotation.data());
  if (options_.noise_orientation > 0) {
    for (double& a : s.rpy) a += options_.noise_orientation * normal_(noise_rng_);
  }
  const double cy = std::cos(s.rpy[2]), sy = std::sin(s.rpy[2]);
  for (int i = 0; i < 3; ++i) {
    s.base_velocity_world[i] = vel[3 + i];
    if (options_.noise_velocity > 0) s.base_velocity_world[i] += options_.noise_velocity * normal_(noise_rng_);
  }
  const Vec3& v = s.base_velocity_world;
  s.base_velocity_heading = {cy * v[0] + sy * v[1], -sy * v[0] + cy * v[1], v[2]};
  double w[3] = {vel[0], vel[1], vel[2]};
  if (options_.noise_gyro > 0) {
    for (double& x : w) x += options_.noise_gyro * normal_(noise_rng_);
  }
  s.angular_velocity_heading = {cy * w[0] + sy * w[1], -sy * w[0] + cy * w[1], w[2]};

  // Center of mass of the whole robot (the base's subtree).
  for (int i = 0; i < 3; ++i) s.com[i] = d->subtree_com[3 * base + i];
  if (options_.measure_com_velocity) {
    // COM velocity: mass-weighted body COM velocities.
    double total = 0, cv[3] = {0, 0, 0};
    for (int b = 1; b < m->nbody; ++b) {
      double bv[6];
      mj_objectVelocity(m, d, mjOBJ_XBODY, b, bv, 0);
      // XBODY velocity is at the body frame; shift to the body COM.
      double r[3], wxr[3];
      for (int i = 0; i < 3; ++i) r[i] = d->xipos[3 * b + i] - d->xpos[3 * b + i];
      mju_cross(wxr, bv, r);
      for (int i = 0; i < 3; ++i) cv[i] += m->body_mass[b] * (bv[3 + i] + wxr[i]);
      total += m->body_mass[b];
    }
    for (int i = 0; i < 3; ++i) s.com_velocity[i] = total > 0 ? cv[i] / total : 0;
  }

  // Feet: site pose, body velocity, and the ground reaction summed over foot contacts.
  for (int side = 0; side < 2; ++side) {
    const robot::SideIndex& si = index().side[side];
    FootState& f = s.foot[side];
    for (int i = 0; i < 3; ++i) f.position[i] = d->site_xpos[3 * si.foot_site + i];
    for (int i = 0; i < 9; ++i) f.rotation[i] = d->xmat[9 * si.foot_body + i];
    double fv[6];
    mj_objectVelocity(m, d, mjOBJ_SITE, si.foot_site, fv, 0);
    for (int i = 0; i < 3; ++i) {
      f.angular_velocity[i] = fv[i];
      f.linear_velocity[i] = fv[3 + i];
    }
    f.grf = {0, 0, 0};
    f.contact = false;
  }
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    for (int side = 0; side < 2; ++side) {
      const std::vector<int>& geoms = index().side[side].foot_geoms;
      const bool is1 = std::find(geoms.begin(), geoms.end(), con.geom1) != geoms.end();
      const bool is2 = std::find(geoms.begin(), geoms.end(), con.geom2) != geoms.end();
      if (!is1 && !is2) continue;
      double local[6], world[3];
      mj_contactForce(m, d, c, local);
      // Contact frame rows are the normal and two tangents; the force acts on geom2
      // along +normal (normal points from geom1 to geom2).
      for (int i = 0; i < 3; ++i) {
        world[i] = con.frame[i] * local[0] + con.frame[3 + i] * local[1] + con.frame[6 + i] * local[2];
      }
      const double sign = is2 ? 1 : -1;
      for (int i = 0; i < 3; ++i) s.foot[side].grf[i] += sign * world[i];
      s.foot[side].contact = true;
    }
  }

  std::memcpy(s.qpos.data(), d->qpos, sizeof(double) * m->nq);
  std::memcpy(s.qvel.data(), d->qvel, sizeof(double) * m->nv);
  if (options_.noise_joint_pos > 0 || options_.noise_joint_vel > 0) {
    for (const robot::ActuatorIndex& a : index().actuators) {
      s.qpos[a.qpos] += options_.noise_joint_pos * normal_(noise_rng_);
      s.qvel[a.dof] += options_.noise_joint_vel * normal_(noise_rng_);
    }
  }
  return s;
}

}  // namespace cascade::sim
