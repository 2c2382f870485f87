// The Python binding `cascade._cascade`: robots, policies, scenarios and the report, over
// the same library the CLI uses. Every failure of the library (its one-line message)
// becomes a cascade.Error; a wrong shape or size is a ValueError. The Python package
// (python/cascade/__init__.py) adds the scenario-from-dict conversion and the step-level
// environment on top.
#include <cascade/policy_inference.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/control/features.h"
#include "cascade/control/motion_policy.h"
#include "cascade/eval/evaluation.h"
#include "cascade/eval/report.h"
#include "cascade/eval/scenario.h"
#include "cascade/robot/robot_model.h"
#include "cascade/train/episode.h"
#include "cascade/train/step_envs.h"

namespace py = pybind11;

namespace cascade::python {
namespace {

// Raised for every error the library reports (bad files, configs, scenarios, policies).
PyObject* g_error = nullptr;

[[noreturn]] void Raise(const std::string& message) {
  PyErr_SetString(g_error, message.c_str());
  throw py::error_already_set();
}

void Check(bool ok, const std::string& error) {
  if (!ok) Raise(error);
}

// A robot as the CLI loads it: the description, the model, and every layer's section read.
struct Robot {
  robot::RobotAsset asset;

  static Robot Load(const std::string& name_or_path) {
    Robot r;
    std::string error;
    Check(train::LoadCheckedRobot(name_or_path, &r.asset, &error), error);
    return r;
  }
  const robot::RobotDescription& d() const { return asset.description; }
};

struct Policy {
  policy::Policy net;
  std::string robot;  // The robot it was made or checked for.
};

py::array_t<double> ToArray(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<double> FromArray(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, size_t expected,
                              const char* what) {
  if (a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != expected) {
    throw py::value_error(std::string(what) + ": expected a 1-D array of " + std::to_string(expected) +
                          " numbers, got shape " + py::str(py::make_tuple(a.request().shape)).cast<std::string>());
  }
  return std::vector<double>(a.data(), a.data() + expected);
}

py::object JsonToPython(const nlohmann::ordered_json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

nlohmann::json PythonToJson(const py::object& o) {
  if (o.is_none()) return nullptr;
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

// An N x k array of the rows' values (k fixed by the first row or given).
template <class Row, class F>
py::array_t<double> Column(const std::vector<Row>& rows, size_t k, F get) {
  py::array_t<double> a(
      k == 1 ? std::vector<py::ssize_t>{static_cast<py::ssize_t>(rows.size())}
             : std::vector<py::ssize_t>{static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(k)});
  double* out = a.mutable_data();
  for (size_t i = 0; i < rows.size(); ++i) get(rows[i], out + i * k);
  return a;
}

py::dict SeriesDict(const eval::EvalResult& r) {
  const std::vector<eval::Sample>& s = r.samples;
  const size_t nu = r.joints.size();
  py::dict d;
  d["t"] = Column(s, 1, [](const eval::Sample& x, double* o) { o[0] = x.t; });
  d["position"] =
      Column(s, 3, [](const eval::Sample& x, double* o) { std::copy(x.position.begin(), x.position.end(), o); });
  d["rpy"] = Column(s, 3, [](const eval::Sample& x, double* o) { std::copy(x.rpy.begin(), x.rpy.end(), o); });
  d["velocity"] =
      Column(s, 3, [](const eval::Sample& x, double* o) { std::copy(x.velocity.begin(), x.velocity.end(), o); });
  d["vbar"] = Column(s, 2, [](const eval::Sample& x, double* o) { o[0] = x.vbar_x, o[1] = x.vbar_y; });
  d["step_velocity"] = Column(s, 2, [](const eval::Sample& x, double* o) { o[0] = x.step_vx, o[1] = x.step_vy; });
  d["command"] = Column(s, 3, [](const eval::Sample& x, double* o) {
    o[0] = x.command.vx, o[1] = x.command.vy, o[2] = x.command.heading;
  });
  d["stance"] = Column(s, 1, [](const eval::Sample& x, double* o) { o[0] = x.stance == robot::kLeft ? 0 : 1; });
  d["phase"] = Column(s, 1, [](const eval::Sample& x, double* o) { o[0] = x.phase; });
  d["steps"] = Column(s, 1, [](const eval::Sample& x, double* o) { o[0] = static_cast<double>(x.steps); });
  d["push_force"] =
      Column(s, 3, [](const eval::Sample& x, double* o) { std::copy(x.push_force.begin(), x.push_force.end(), o); });
  auto joint = [&](std::vector<double> eval::Sample::*field) {
    return Column(s, nu, [&](const eval::Sample& x, double* o) {
      const std::vector<double>& v = x.*field;
      for (size_t i = 0; i < nu; ++i) o[i] = i < v.size() ? v[i] : NAN;
    });
  };
  d["q"] = joint(&eval::Sample::q);
  d["qd"] = joint(&eval::Sample::qd);
  d["q_ref"] = joint(&eval::Sample::q_ref);
  d["torque"] = joint(&eval::Sample::torque);
  return d;
}

py::dict StepsDict(const eval::EvalResult& r) {
  const std::vector<eval::StepSample>& s = r.step_samples;
  py::dict d;
  d["t"] = Column(s, 1, [](const eval::StepSample& x, double* o) { o[0] = x.t; });
  d["velocity"] = Column(s, 2, [](const eval::StepSample& x, double* o) { o[0] = x.vx, o[1] = x.vy; });
  d["command"] = Column(s, 3, [](const eval::StepSample& x, double* o) {
    o[0] = x.command.vx, o[1] = x.command.vy, o[2] = x.command.heading;
  });
  d["yaw"] = Column(s, 1, [](const eval::StepSample& x, double* o) { o[0] = x.yaw; });
  d["yaw_error"] = Column(s, 1, [](const eval::StepSample& x, double* o) { o[0] = x.yaw_error; });
  d["tracked"] = Column(s, 1, [](const eval::StepSample& x, double* o) { o[0] = x.tracked ? 1 : 0; });
  return d;
}

eval::Scenario ParseScenarioArg(const std::string& name_or_file, const std::string& toml_text) {
  eval::Scenario scenario;
  std::string error;
  if (!toml_text.empty()) {
    Check(eval::ParseScenario(toml_text, "<scenario dict>", "python", &scenario, &error), error);
  } else {
    Check(eval::FindScenario(name_or_file, &scenario, &error), error);
  }
  return scenario;
}

py::tuple RunScenarioPy(const Robot& robot, const Policy& policy, const std::string& name_or_file,
                        const std::string& toml_text, double sample_period, double tracking_start,
                        const std::string& policy_path) {
  const eval::Scenario scenario = ParseScenarioArg(name_or_file, toml_text);
  eval::EvalOptions options;
  options.sample_period = sample_period;
  options.tracking_start = tracking_start;
  options.policy_path = policy_path;
  eval::EvalResult result;
  std::string error;
  bool ok = false;
  {
    py::gil_scoped_release release;  // Other Python threads run while it simulates.
    ok = eval::RunScenario(robot.asset, policy.net, scenario, options, &result, &error);
  }
  Check(ok, error);
  return py::make_tuple(JsonToPython(eval::SummaryJson(result)), SeriesDict(result), StepsDict(result),
                        py::cast(result.joints));
}

py::object RunReportPy(const Robot& robot, const Policy& policy, const std::string& out, bool quick, double vx,
                       int threads, const std::string& policy_path, const std::string& progress_csv) {
  eval::ReportConfig config = quick ? eval::QuickReportConfig(vx) : eval::FullReportConfig(vx);
  config.policy_path = policy_path;
  config.progress_csv = progress_csv;
  eval::Report report(config, robot.d());
  eval::ReportHooks hooks;
  std::string error;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = eval::RunReport(robot.asset, policy.net, threads, hooks, &report, &error);
  }
  Check(ok, error);
  eval::ReportExtras extras;
  extras.generator = "cascade (Python)";
  extras.video_note = "not recorded (the Python binding reports without video; `cascade report` records it)";
  std::vector<std::string> warnings;
  Check(eval::WriteReport(report, out, extras, &warnings, &error), error);
  return JsonToPython(eval::ReportJson(report, extras));
}

// N step-level environments (train::StepEnvs) with numpy in and out.
class VectorEnv {
 public:
  VectorEnv(const Robot& robot, int count, int threads, int episode_steps, double vx_min, double vx_max, double vy_min,
            double vy_max, bool randomize, int pool_count, uint64_t pool_seed, const std::string& terrain,
            const std::vector<std::tuple<double, double, double, double, double, bool>>& pushes)
      : robot_(robot) {
    train::StepEnvOptions o = train::DefaultStepEnvOptions(robot.d());
    o.count = count;
    o.threads = threads;
    if (episode_steps > 0) o.episode.steps = episode_steps;
    if (!std::isnan(vx_min)) o.episode.vx_min = vx_min;
    if (!std::isnan(vx_max)) o.episode.vx_max = vx_max;
    if (!std::isnan(vy_min)) o.episode.vy_min = vy_min;
    if (!std::isnan(vy_max)) o.episode.vy_max = vy_max;
    o.episode.randomize = randomize;
    if (pool_count > 0) o.pool.count = pool_count;
    o.pool.seed = pool_seed;
    o.terrain = terrain;
    for (const auto& [start, duration, fx, fy, fz, heading] : pushes) {
      o.pushes.push_back({start, duration, {fx, fy, fz}, heading});
    }
    if (!(o.episode.vx_min <= o.episode.vx_max && o.episode.vy_min <= o.episode.vy_max)) {
      throw py::value_error("VectorEnv: command ranges need min <= max");
    }
    std::string error;
    {
      py::gil_scoped_release release;  // Building the start states simulates.
      envs_ = train::StepEnvs::Create(robot_.asset, o, &error);
    }
    Check(envs_ != nullptr, error);
    options_ = o;
  }

  int count() const { return envs_->count(); }

  py::array_t<double> Reset(const std::vector<uint64_t>& seeds) {
    if (static_cast<int>(seeds.size()) != count()) {
      throw py::value_error("VectorEnv.reset: expected " + std::to_string(count()) + " seeds, got " +
                            std::to_string(seeds.size()));
    }
    py::array_t<double> obs({count(), envs_->observation_size()});
    double* out = obs.mutable_data();
    {
      py::gil_scoped_release release;
      envs_->Reset(seeds.data(), out);
    }
    return obs;
  }

  py::array_t<double> ResetOne(int i, uint64_t seed) {
    CheckIndex(i);
    py::array_t<double> obs(envs_->observation_size());
    double* out = obs.mutable_data();
    {
      py::gil_scoped_release release;
      envs_->ResetOne(i, seed, out);
    }
    return obs;
  }

  py::tuple Step(const py::array_t<double, py::array::c_style | py::array::forcecast>& actions) {
    const int n = count(), m = envs_->action_size();
    if (actions.ndim() != 2 || actions.shape(0) != n || actions.shape(1) != m) {
      throw py::value_error("VectorEnv.step: expected actions of shape (" + std::to_string(n) + ", " +
                            std::to_string(m) + "), got " +
                            py::str(py::make_tuple(actions.request().shape)).cast<std::string>());
    }
    const double* a = actions.data();
    for (py::ssize_t k = 0; k < actions.size(); ++k) {
      if (!std::isfinite(a[k])) throw py::value_error("VectorEnv.step: actions must be finite");
    }
    py::array_t<double> obs({n, envs_->observation_size()});
    py::array_t<double> rewards(n);
    py::array_t<bool> terminated(n), truncated(n);
    double* o = obs.mutable_data();
    double* r = rewards.mutable_data();
    bool* te = terminated.mutable_data();
    bool* tr = truncated.mutable_data();
    {
      py::gil_scoped_release release;
      envs_->Step(a, o, r, te, tr);
    }
    return py::make_tuple(obs, rewards, terminated, truncated);
  }

  py::dict EpisodeInfo(int i) const {
    CheckIndex(i);
    const train::EpisodeResult& e = envs_->episode(i);
    py::dict d;
    d["episode_return"] = e.total;
    d["sim_steps"] = envs_->runner(i).stepped_ticks();
    d["walking_steps"] = envs_->runner(i).stepped_queries();
    d["command"] = py::make_tuple(e.vx_cmd, e.vy_cmd);
    d["terminated"] = e.terminated;
    d["termination"] = std::string(train::TerminationName(e.termination));
    d["done"] = envs_->done(i);
    return d;
  }

  py::dict RunEpisode(const Policy& policy, uint64_t seed) {
    if (policy.net.ParameterCount() != control::MakePolicy(robot_.d()).ParameterCount()) {
      throw py::value_error("VectorEnv.trainer_episode: the policy's structure does not fit the robot");
    }
    const std::vector<double> params = control::GetParameters(policy.net);
    train::EpisodeResult e;
    {
      py::gil_scoped_release release;
      e = envs_->RunEpisode(params, seed);
    }
    py::dict d;
    d["episode_return"] = e.total;
    d["sim_steps"] = e.sim_steps;
    d["walking_steps"] = e.policy_queries;
    d["terminated"] = e.terminated;
    d["termination"] = std::string(train::TerminationName(e.termination));
    return d;
  }

  const train::StepEnvs& envs() const { return *envs_; }
  const train::StepEnvOptions& options() const { return options_; }

 private:
  void CheckIndex(int i) const {
    if (i < 0 || i >= count()) throw py::index_error("VectorEnv: no environment " + std::to_string(i));
  }

  Robot robot_;
  std::unique_ptr<train::StepEnvs> envs_;
  train::StepEnvOptions options_;
};

void BindStepEnv(py::module_& m) {
  py::class_<VectorEnv>(m, "VectorEnv",
                        "N step-level environments of the paper's MDP, stepped together on C++ threads: one action "
                        "= one walking step's Bezier coefficients; observation = the features G; reward = (13) summed "
                        "over the step; termination = (27). Each episode is a training episode of its seed.")
      .def(py::init<const Robot&, int, int, int, double, double, double, double, bool, int, uint64_t,
                    const std::string&, const std::vector<std::tuple<double, double, double, double, double, bool>>&>(),
           py::arg("robot"), py::arg("count") = 1, py::arg("threads") = 0, py::arg("episode_steps") = 0,
           py::arg("vx_min") = NAN, py::arg("vx_max") = NAN, py::arg("vy_min") = NAN, py::arg("vy_max") = NAN,
           py::arg("randomize") = true, py::arg("pool_count") = 0, py::arg("pool_seed") = 1,
           py::arg("terrain") = "flat",
           py::arg("pushes") = std::vector<std::tuple<double, double, double, double, double, bool>>{},
           "terrain: as `cascade stand --terrain` (flat, slope:DEG[:HEADING], rough:AMP:WAVE[:SEED]); pushes: "
           "(start s, duration s, fx, fy, fz N, heading_frame) on the base, in every episode.")
      .def_property_readonly("count", &VectorEnv::count)
      .def_property_readonly("observation_size", [](const VectorEnv& e) { return e.envs().observation_size(); })
      .def_property_readonly("action_size", [](const VectorEnv& e) { return e.envs().action_size(); })
      .def_property_readonly("action_low", [](const VectorEnv& e) { return ToArray(e.envs().action_low()); })
      .def_property_readonly("action_high", [](const VectorEnv& e) { return ToArray(e.envs().action_high()); })
      .def_property_readonly("episode_steps", [](const VectorEnv& e) { return e.options().episode.steps; })
      .def("reset", &VectorEnv::Reset, py::arg("seeds"),
           "Starts every environment's episode; returns N x F observations.")
      .def("reset_one", &VectorEnv::ResetOne, py::arg("index"), py::arg("seed"))
      .def("step", &VectorEnv::Step, py::arg("actions"),
           "One walking step of each environment: returns (observations, rewards, terminated, truncated).")
      .def("episode_info", &VectorEnv::EpisodeInfo, py::arg("index"))
      .def("trainer_episode", &VectorEnv::RunEpisode, py::arg("policy"), py::arg("seed"),
           "The trainer's own episode (EpisodeRunner::Run) of `policy` for `seed`, for comparison.");
}

}  // namespace

PYBIND11_MODULE(_cascade, m) {
  m.doc() = "cascade: velocity-commanded bipedal walking with the cascade motion policy (MuJoCo)";
  g_error = PyErr_NewExceptionWithDoc("cascade.Error",
                                      "An error the cascade library reported: a bad file, config, scenario or policy "
                                      "(the message names the file and the problem).",
                                      PyExc_RuntimeError, nullptr);
  m.attr("Error") = py::handle(g_error);

  py::class_<Robot>(m, "Robot", "A robot: its robot.toml, its MJCF, and every section read and checked.")
      .def(py::init(&Robot::Load), py::arg("name_or_path"),
           "Loads a shipped robot by name ('cassie', 'digit', 'rabbit') or a folder with robot.toml.")
      .def_property_readonly("name", [](const Robot& r) { return r.d().name; })
      .def_property_readonly("planar", [](const Robot& r) { return r.d().planar; })
      .def_property_readonly("nominal_height", [](const Robot& r) { return r.d().nominal_height; })
      .def_property_readonly("step_duration", [](const Robot& r) { return r.d().step_duration; })
      .def_property_readonly(
          "path", [](const Robot& r) { return r.asset.description_path; }, "Its robot.toml.")
      .def_property_readonly(
          "feature_names", [](const Robot& r) { return control::FeatureNames(r.d().planar); },
          "The features G the motion policy sees, in order.")
      .def_property_readonly(
          "policy_joints",
          [](const Robot& r) {
            py::list joints;
            for (const robot::PolicyJointSpec& j : r.d().policy.joints) {
              joints.append(py::make_tuple(j.role, j.lo, j.hi));
            }
            return joints;
          },
          "(role, lo, hi) per planned joint: each plans 4 Bezier coefficients within [lo, hi] rad.")
      .def("__repr__", [](const Robot& r) { return "<cascade.Robot " + r.d().name + ">"; });

  py::class_<Policy>(m, "Policy", "A motion policy: the MLP that plans one step's Bezier coefficients.")
      .def_static(
          "load",
          [](const std::string& path, const Robot& robot) {
            Policy p;
            std::string error;
            Check(control::LoadPolicyForRobot(path, robot.d(), &p.net, &error), error);
            p.robot = robot.d().name;
            return p;
          },
          py::arg("path"), py::arg("robot"), "Loads a policy file and checks that it fits the robot.")
      .def_static(
          "zeros",
          [](const Robot& robot) {
            return Policy{control::MakePolicy(robot.d()), robot.d().name};
          },
          py::arg("robot"), "All weights and biases zero: every coefficient mid-range.")
      .def_static(
          "random",
          [](const Robot& robot, uint64_t seed, double output_scale) {
            Policy p{control::MakePolicy(robot.d()), robot.d().name};
            const std::vector<double> params = control::RandomParameters(p.net, seed, output_scale);
            control::SetParameters(params.data(), &p.net);
            return p;
          },
          py::arg("robot"), py::arg("seed") = 1, py::arg("output_scale") = 0.1,
          "The trainer's random initialization (He-normal hidden layers, a small output layer).")
      .def_static(
          "fixed",
          [](const Robot& robot, const std::vector<double>& coefficients) {
            Policy p;
            std::string error;
            Check(control::MakeFixedPolicy(robot.d(), coefficients, &p.net, &error), error);
            p.robot = robot.d().name;
            return p;
          },
          py::arg("robot"), py::arg("coefficients"),
          "A policy that plans these coefficients (N x 4, joint-major) whatever the features.")
      .def_property_readonly("input_count", [](const Policy& p) { return p.net.input_count(); })
      .def_property_readonly("output_count", [](const Policy& p) { return p.net.output_count(); })
      .def_property_readonly("parameter_count", [](const Policy& p) { return p.net.ParameterCount(); })
      .def_property_readonly("robot", [](const Policy& p) { return p.robot; })
      .def_property(
          "parameters", [](const Policy& p) { return ToArray(control::GetParameters(p.net)); },
          [](Policy& p, const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
            const std::vector<double> v = FromArray(a, p.net.ParameterCount(), "Policy.parameters");
            control::SetParameters(v.data(), &p.net);
          },
          "The flat parameter vector (a copy): layer by layer, weights row-major, then biases.")
      .def(
          "infer",
          [](const Policy& p, const std::vector<double>& features) {
            if (static_cast<int>(features.size()) != p.net.input_count()) {
              throw py::value_error("Policy.infer: expected " + std::to_string(p.net.input_count()) +
                                    " features, got " + std::to_string(features.size()));
            }
            std::vector<double> scratch(p.net.ScratchSize()), action(p.net.output_count());
            p.net.Evaluate(features.data(), action.data(), scratch.data());
            return action;
          },
          py::arg("features"),
          "The planned coefficients for these features, through include/cascade/policy_inference.h.")
      .def(
          "save",
          [](const Policy& p, const std::string& path, const py::object& metadata) {
            std::string error;
            Check(control::SavePolicy(p.net, PythonToJson(metadata), path, &error), error);
          },
          py::arg("path"), py::arg("metadata") = py::none(), "Writes the policy file atomically.")
      .def(
          "text", [](const Policy& p) { return control::PolicyText(p.net, nullptr); }, "The policy file's text.")
      .def("__repr__", [](const Policy& p) {
        return "<cascade.Policy for " + p.robot + ": " + std::to_string(p.net.input_count()) + " features -> " +
               std::to_string(p.net.output_count()) + " coefficients, " + std::to_string(p.net.ParameterCount()) +
               " parameters>";
      });

  m.def(
      "scenario_names",
      [] {
        std::vector<std::string> names;
        for (const eval::BuiltinScenario& s : eval::BuiltinScenarios()) names.push_back(s.name);
        return names;
      },
      "The built-in scenarios.");
  m.def("_run_scenario", &RunScenarioPy, py::arg("robot"), py::arg("policy"), py::arg("name_or_file"),
        py::arg("toml_text"), py::arg("sample_period"), py::arg("tracking_start"), py::arg("policy_path"));
  m.def("_run_report", &RunReportPy, py::arg("robot"), py::arg("policy"), py::arg("out"), py::arg("quick"),
        py::arg("vx"), py::arg("threads"), py::arg("policy_path"), py::arg("progress_csv"));
  BindStepEnv(m);
}

}  // namespace cascade::python
