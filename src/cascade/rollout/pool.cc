#include "cascade/rollout/pool.h"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "cascade/control/balance.h"
#include "cascade/rollout/rollout.h"
#include "cascade/io/files.h"

namespace cascade::rollout {

using sim::Measurements;
namespace {

constexpr int kPoolVersion = 1;

struct Point {
  double x, y;
};

double Cross(const Point& o, const Point& a, const Point& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Signed distance of p inside the convex hull of pts (negative outside). Fixed-size work.
double HullMargin(std::vector<Point> pts, const Point& p) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::vector<Point> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k > 0 ? k - 1 : 0);
  if (hull.size() < 3) return -INFINITY;
  double margin = INFINITY;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Point& a = hull[i];
    const Point& b = hull[(i + 1) % hull.size()];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-9) continue;
    margin = std::min(margin, Cross(a, b, p) / len);
  }
  return margin;
}

}  // namespace

BalanceCheck CheckBalanced(Simulation& sim) {
  const Measurements& s = sim.Measure();
  BalanceCheck c;
  const mjModel* m = sim.model();
  const mjData* d = sim.data();
  double speed = 0;
  for (double v : s.base_velocity_world) speed = std::max(speed, std::abs(v));
  for (double w : s.angular_velocity_heading) speed = std::max(speed, std::abs(w));
  c.max_speed = speed;
  std::vector<Point> contacts;
  for (int i = 0; i < d->ncon; ++i) {
    for (const robot::SideIndex& si : sim.index().side) {
      const int g1 = d->contact[i].geom1, g2 = d->contact[i].geom2;
      if (std::count(si.foot_geoms.begin(), si.foot_geoms.end(), g1) ||
          std::count(si.foot_geoms.begin(), si.foot_geoms.end(), g2)) {
        contacts.push_back({d->contact[i].pos[0], d->contact[i].pos[1]});
      }
    }
  }
  if (sim.description().planar) {
    double lo = INFINITY, hi = -INFINITY;
    for (const Point& p : contacts) {
      lo = std::min(lo, p.x);
      hi = std::max(hi, p.x);
    }
    c.com_margin = contacts.empty() ? -INFINITY : std::min(s.com[0] - lo, hi - s.com[0]);
  } else {
    c.com_margin = HullMargin(contacts, {s.com[0], s.com[1]});
  }
  (void)m;
  if (!s.foot[0].contact || !s.foot[1].contact) {
    c.reason = "a foot is off the ground";
  } else if (speed > 0.05) {
    c.reason = "base still moving (" + std::to_string(speed) + ")";
  } else if (!(c.com_margin > 0.01)) {
    c.reason = "COM not over the support (margin " + std::to_string(c.com_margin) + " m)";
  } else if (std::abs(s.rpy[0]) > 0.15 || std::abs(s.rpy[1]) > 0.15) {
    c.reason = "base tilted";
  }
  c.balanced = c.reason.empty();
  return c;
}

bool BuildPool(const World& world, const PoolOptions& o, StatePool* pool, std::string* error,
               void (*progress)(int, int)) {
  control::StandSpec gains;
  if (!control::ReadStandSpec(world.description(), &gains, error)) return false;
  Simulation sim(world);
  control::StandingController controller(sim.model(), sim.index(), sim.description(), gains);
  Rollout settle(sim, controller);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(-1, 1);
  StatePool out;
  out.robot = world.description().name;
  out.nq = sim.model()->nq;
  out.nv = sim.model()->nv;
  const bool planar = world.description().planar;
  int attempts = 0;
  std::string last_reason;  // Why the last rejected attempt was not balanced.
  while (static_cast<int>(out.states.size()) < o.count) {
    if (++attempts > 4 * o.count) {
      *error = fmt::format(
          "could not balance the robot for the pool: only {} of {} states after {} attempts; the last: {} after "
          "settling {:g} s (check pool.settle_seconds, the perturbations pool.height_range {:g} m, com_range {:g} m, "
          "tilt_range {:g} rad, and the robot's stand keyframe and [stand] gains)",
          out.states.size(), o.count, attempts - 1, last_reason, o.settle_seconds, o.height_range, o.com_range,
          o.tilt_range);
      return false;
    }
    const double yaw = planar ? 0 : o.yaw_range * u(rng);
    sim.ResetToStand(0, 0, yaw);
    control::StandTarget target;
    target.height_offset = o.height_range * u(rng);
    target.com_forward = o.com_range * u(rng);
    target.com_left = planar ? 0 : o.com_range * u(rng);
    target.pitch = o.tilt_range * u(rng);
    target.roll = planar ? 0 : o.tilt_range * u(rng);
    target.yaw = yaw;
    controller.SetTarget(target);
    settle.Start(static_cast<int>(o.settle_seconds / sim.model()->opt.timestep));
    if (settle.Run() == End::kUnstable) {
      last_reason = "the simulation diverged (check the robot's timestep)";
      continue;
    }
    const BalanceCheck check = CheckBalanced(sim);
    if (!check.balanced) {
      last_reason = check.reason;
      continue;
    }
    State state = sim.Save();
    state.time = 0;
    out.states.push_back(std::move(state));
    if (progress) progress(static_cast<int>(out.states.size()), o.count);
  }
  *pool = std::move(out);
  return true;
}

bool SavePool(const StatePool& pool, const std::string& path, std::string* error) {
  nlohmann::json j;
  j["format"] = "cascade-pool";
  j["version"] = kPoolVersion;
  j["robot"] = pool.robot;
  j["nq"] = pool.nq;
  j["nv"] = pool.nv;
  j["states"] = nlohmann::json::array();
  for (const State& s : pool.states) j["states"].push_back({{"qpos", s.qpos}, {"qvel", s.qvel}});
  return io::WriteFileAtomically(path, j.dump(1) + "\n", error);
}

bool LoadPool(const std::string& path, StatePool* pool, std::string* error) {
  std::string text;
  if (!io::ReadFile(path, &text, error)) return false;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    *error = path + ": not valid JSON (truncated or corrupt pool file)";
    return false;
  }
  try {
    if (j.value("format", "") != "cascade-pool") {
      *error = path + ": not a cascade pool file (format is not \"cascade-pool\")";
      return false;
    }
    const nlohmann::json& version = j.at("version");
    if (!version.is_number_integer() || version.get<int64_t>() != kPoolVersion) {
      *error = path + ": unsupported pool version " + version.dump();
      return false;
    }
    StatePool p;
    p.robot = j.at("robot").get<std::string>();
    p.nq = j.at("nq").get<int>();
    p.nv = j.at("nv").get<int>();
    for (const auto& s : j.at("states")) {
      State state;
      state.qpos = s.at("qpos").get<std::vector<double>>();
      state.qvel = s.at("qvel").get<std::vector<double>>();
      if (static_cast<int>(state.qpos.size()) != p.nq || static_cast<int>(state.qvel.size()) != p.nv) {
        *error = path + ": state " + std::to_string(p.states.size()) + " has the wrong size";
        return false;
      }
      for (double x : state.qpos) {
        if (!std::isfinite(x)) {
          *error = path + ": state " + std::to_string(p.states.size()) + " holds a non-finite number";
          return false;
        }
      }
      p.states.push_back(std::move(state));
    }
    if (p.states.empty()) {
      *error = path + ": the pool holds no states";
      return false;
    }
    *pool = std::move(p);
  } catch (const nlohmann::json::exception& e) {
    *error = path + ": malformed pool file (" + std::string(e.what()) + ")";
    return false;
  }
  return true;
}

}  // namespace cascade::rollout
