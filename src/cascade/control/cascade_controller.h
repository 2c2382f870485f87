// The cascade controller pi = pi_m o pi_y o G (8): every control tick it updates the
// per-step velocity average, switches stance when the swing foot lands, queries the motion
// policy once per step, evaluates the Bezier references, applies the feedback regulations
// and the torso torque regulation, and tracks the result with joint PD (21) within the
// actuator limits (5). Allocation-free and deterministic after construction.
#pragma once

#include <cascade/policy_inference.h>

#include <array>
#include <vector>

#include "cascade/control/controller.h"
#include "cascade/control/features.h"
#include "cascade/control/measurements.h"
#include "cascade/control/regulator.h"
#include "cascade/control/step_plan.h"
#include "cascade/robot/robot_model.h"

namespace cascade::control {

/// What ended a step (III-C): the swing foot's ground reaction crossing gait.grf_threshold
/// after gait.min_phase, or one of the two guards. kMinPhase: the foot was already loaded
/// when tau reached min_phase (it landed early, or never lifted), so the guard, not the
/// landing, set the step's length. kMaxPhase: no landing by max_phase.
enum class StepEnd { kGround, kMinPhase, kMaxPhase };
inline constexpr int kStepEndKinds = 3;

/// What the controller did in its last tick (for logs, plots and tests).
struct ControllerStatus {
  robot::Side stance = robot::kRight;
  double phase = 0;         ///< tau of the current step.
  bool switched = false;    ///< A new step started this tick.
  long steps = 0;           ///< Steps started since Reset.
  long policy_queries = 0;  ///< Motion policy evaluations since Reset.
  VelocityState velocity;
  Regulation regulation;
  double last_step_duration = 0;  ///< Duration of the step that ended last (s).
  StepEnd last_step_end = StepEnd::kGround;  ///< What ended the step that ended last.
  /// Whether the swing foot of that step was ever unloaded (its ground reaction below
  /// gait.grf_threshold): false means it dragged along the ground the whole step.
  bool last_step_lifted = true;
  /// How long the min_phase guard held that step after its swing foot touched down (the
  /// last rise of its ground reaction above gait.grf_threshold), in s; 0 unless the guard
  /// ended it. A few ms means the ground all but decided the step.
  double last_step_guard_hold = 0;
  /// Mean heading-frame velocity over the whole step that ended last (m/s): the paper's
  /// "per-step average velocity", whatever window the regulations average over.
  double step_average_x = 0, step_average_y = 0;
  long last_step_ticks = 0;  ///< Control ticks that step_average_x, _y average over.
};

class CascadeController final : public Controller {
 public:
  /// Built for a robot: its compiled model (joint directions for the regulator, the control
  /// period), joint index and description, its regulator parameters (ReadRegulatorSpec),
  /// and a policy that fits it (LoadPolicyForRobot checks that). Needs no simulation: on
  /// hardware, build the index from the robot's MJCF. Lifetime: holds `index` and
  /// `description` by reference (they must outlive the controller; `model` is only read
  /// here); `regulation` and `policy` are copied. A copy (a snapshot of the
  /// controller's state, as the tests take) shares them; assignment is deleted.
  CascadeController(const mjModel* model, const robot::RobotIndex& index, const robot::RobotDescription& description,
                    const RegulatorSpec& regulation, const policy::Policy& policy);
  CascadeController(const CascadeController&) = default;
  CascadeController& operator=(const CascadeController&) = delete;

  /// Starts walking from the current state: right stance first, a fresh step at `m.time`.
  void Reset(const Measurements& m);

  /// The command to walk at. The velocities followed ramp toward it at
  /// gait.command_acceleration (at once when that is 0); the heading is taken at once.
  void SetCommand(const VelocityCommand& command);
  /// What was last given to SetCommand.
  const VelocityCommand& target_command() const { return target_; }
  /// What the controller follows this tick (features, regulations): the ramped command.
  const VelocityCommand& command() const { return command_; }

  /// The phase before which no ground reaction ends a step (the min_phase guard):
  /// `tau` in (0, gait.max_phase), or 0 for the description's gait.min_phase (the default).
  /// Training's gait search may step under a guard of its own (gait_search.min_phase).
  void set_min_phase(double tau) { min_phase_ = tau > 0 ? tau : desc_.gait.min_phase; }
  double min_phase() const { return min_phase_; }

  /// Replaces the policy's parameters (same structure), e.g. for a new ES candidate.
  void SetPolicyParameters(const double* params);
  const policy::Policy& policy() const { return policy_; }

  /// One control tick: joint-side torques, one per actuator (MuJoCo order).
  void Compute(const Measurements& m, double* torques);
  void ComputeTick(const Measurements& m, const mjData*, double* torques) override { Compute(m, torques); }

  /// Step actions from outside instead of the policy (the step-level MDP): at each step's
  /// start (Reset, and the tick of each stance switch) the controller builds the features
  /// and waits (AwaitingDecision) until SetStepAction gives the step's coefficients; a
  /// rollout pauses inside that tick meanwhile. Off (the default): the policy plans.
  void set_external_actions(bool on) { external_actions_ = on; }
  bool AwaitingDecision() const override { return awaiting_action_; }
  /// The coefficients of the step that is waiting (output_count() values, right-stance
  /// layout as the policy's outputs, each inside its joint's range): decoded as the
  /// policy's would be.
  void SetStepAction(const double* action);
  void ResumeTick(const Measurements& m, const mjData*, double* torques) override { Track(m, 0.0, torques); }

  const ControllerStatus& status() const { return status_; }
  const StepPlan& plan() const { return plan_; }
  /// The last feature vector given to the policy (FeatureCount entries).
  const std::vector<double>& features() const { return features_; }
  /// The last action (N x 4 right-stance coefficients).
  const std::vector<double>& action() const { return action_; }
  /// Per actuator: the regulated reference q^reg and qdot^reg of the last tick (NaN where
  /// the joint is torque-regulated rather than tracked).
  const std::vector<double>& reference() const { return q_ref_; }
  const std::vector<double>& reference_velocity() const { return qd_ref_; }

 private:
  void StartStep(const Measurements& m, robot::Side stance);
  void PlanStep(robot::Side stance, const double* qpos);
  // The rest of a tick after the stance switch: regulations, references, PD, limits.
  void Track(const Measurements& m, double tau, double* torques);

  const robot::RobotIndex& index_;
  const robot::RobotDescription& desc_;
  policy::Policy policy_;
  StepPlan plan_;
  FeedbackRegulator regulator_;
  WindowAverage average_;            // Over T_step: the features' vbar.
  WindowAverage regulator_average_;  // Over regulator.velocity_window: the regulations' vbar.
  // regulator.velocity_steps: when > 0, the average over whole steps replaces both windows.
  int velocity_steps_ = 0;
  StepsAverage steps_average_;
  VelocityCommand target_, command_;
  double dt_ = 0;
  ControllerStatus status_;
  double step_start_ = 0;
  double min_phase_ = 0;  // The guard in use: gait.min_phase unless set_min_phase said otherwise.
  double feature_vbar_x_ = 0, feature_vbar_y_ = 0;
  double step_sum_x_ = 0, step_sum_y_ = 0;  // Heading-frame velocity summed over this step's ticks.
  long step_ticks_ = 0;
  bool swing_loaded_ = false;  // The swing foot's ground reaction was above the threshold last tick.
  bool swing_lifted_ = false;  // ... and was below it at some tick of this step.
  double touchdown_time_ = 0;  // When the swing foot's ground reaction last rose above it.
  std::vector<double> features_, action_, scratch_;
  std::vector<double> posture_;       // Keyframe (or locked) angle per actuator.
  std::vector<double> q_ref_, qd_ref_;
  std::vector<int> planned_of_actuator_;  // Per actuator: planned joint index this step, or -1.
  bool external_actions_ = false;
  bool awaiting_action_ = false;
  std::vector<double> step_start_qpos_;  // Joint angles where the waiting step starts.
};

}  // namespace cascade::control
