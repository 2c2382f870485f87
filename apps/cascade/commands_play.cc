// cascade play: drive a policy interactively in a MuJoCo window (GLFW). A build without
// video (CASCADE_WITH_RENDER=OFF) has the subcommand too, and it says why it cannot run.
#if CASCADE_WITH_RENDER
#include <GLFW/glfw3.h>
#endif
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/motion_policy.h"
#include "cascade/eval/evaluation.h"
#include "cascade/eval/scenario.h"
#include "cascade/io/files.h"
#include "cascade/render/video_recorder.h"
#include "cascade/rollout/rollout.h"
#include "cascade/robot/robot_model.h"
#include "cascade/sim/simulation.h"
#include "cascade/sim/terrain.h"
#include "commands.h"

namespace cascade::app {

#if CASCADE_WITH_RENDER
namespace {

struct PlayArgs {
  std::string robot;
  bool no_robot_set = false;
  std::string policy;
  std::string terrain;
};

// The interactive session's state; GLFW callbacks reach it through the window user pointer.
struct PlaySession {
  sim::Simulation* sim = nullptr;
  control::CascadeController* controller = nullptr;
  rollout::Rollout* rollout = nullptr;
  control::VelocityCommand command;
  mjvCamera camera;
  mjvScene scene;
  bool fell = false;
  bool reset_requested = false;
  // Mouse drag state for mjv_moveCamera.
  bool left_down = false, right_down = false;
  double last_x = 0, last_y = 0;
};

constexpr double kPushForce = 150;     // N: a firm shove the shipped policies usually recover from.
constexpr double kPushDuration = 0.1;  // s.

// Pushes the pelvis in the heading frame of the commanded heading: forward, or to the left
// with `sideways`, so the push direction does not depend on where the camera looks.
void PushBase(PlaySession* p, bool sideways) {
  const double yaw = p->sim->Measure().rpy[2];
  const double fx = sideways ? 0 : kPushForce, fy = sideways ? kPushForce : 0;
  const double c = std::cos(yaw), s = std::sin(yaw);
  p->sim->Push({c * fx - s * fy, s * fx + c * fy, 0}, kPushDuration);
}

void OnKey(GLFWwindow* window, int key, int /*scancode*/, int action, int mods) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  auto* p = static_cast<PlaySession*>(glfwGetWindowUserPointer(window));
  const bool shift = (mods & GLFW_MOD_SHIFT) != 0;
  switch (key) {
    case GLFW_KEY_UP: p->command.vx += 0.1; break;
    case GLFW_KEY_DOWN: p->command.vx -= 0.1; break;
    // Shift+Left/Right turns like A/D, for one-handed use of the arrow keys.
    case GLFW_KEY_LEFT:
      if (shift) p->command.heading += 0.2; else p->command.vy += 0.05;
      break;
    case GLFW_KEY_RIGHT:
      if (shift) p->command.heading -= 0.2; else p->command.vy -= 0.05;
      break;
    case GLFW_KEY_A: p->command.heading += 0.2; break;
    case GLFW_KEY_D: p->command.heading -= 0.2; break;
    case GLFW_KEY_0: p->command.vx = p->command.vy = 0; break;
    case GLFW_KEY_P:
    case GLFW_KEY_SPACE:
      if (action == GLFW_PRESS && !p->fell) PushBase(p, shift);
      break;
    case GLFW_KEY_R: p->reset_requested = true; break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
    default: break;
  }
  // Round away the float drift of repeated increments so the overlay shows clean values.
  p->command.vx = std::round(p->command.vx * 100) / 100;
  p->command.vy = std::round(p->command.vy * 100) / 100;
  p->command.heading = std::round(p->command.heading * 100) / 100;
}

void OnMouseButton(GLFWwindow* window, int /*button*/, int /*action*/, int /*mods*/) {
  auto* p = static_cast<PlaySession*>(glfwGetWindowUserPointer(window));
  p->left_down = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  p->right_down = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  glfwGetCursorPos(window, &p->last_x, &p->last_y);
}

void OnCursor(GLFWwindow* window, double x, double y) {
  auto* p = static_cast<PlaySession*>(glfwGetWindowUserPointer(window));
  const double dx = x - p->last_x, dy = y - p->last_y;
  p->last_x = x;
  p->last_y = y;
  if (!p->left_down && !p->right_down) return;
  int width = 1, height = 1;
  glfwGetWindowSize(window, &width, &height);
  const int action = p->left_down ? mjMOUSE_ROTATE_V : mjMOUSE_ZOOM;
  mjv_moveCamera(p->sim->model(), action, dx / height, dy / height, &p->scene, &p->camera);
}

void OnScroll(GLFWwindow* window, double /*dx*/, double dy) {
  auto* p = static_cast<PlaySession*>(glfwGetWindowUserPointer(window));
  mjv_moveCamera(p->sim->model(), mjMOUSE_ZOOM, 0, -0.05 * dy, &p->scene, &p->camera);
}

// The keys' command, given to the controller before each tick.
struct KeyboardCommand final : rollout::Observer {
  PlaySession* session = nullptr;
  void BeforeTick(rollout::Rollout&) override { session->controller->SetCommand(session->command); }
};

void ResetSession(PlaySession* p) {
  p->sim->ResetToStand(0, 0, 0);
  p->command = {};
  p->controller->SetCommand(p->command);
  p->controller->Reset(p->sim->Measure());
  p->rollout->Start(-1);  // Until it falls or the window closes.
  p->fell = false;
  p->reset_requested = false;
}

constexpr const char* kKeyHelpTitles = "Up/Down\nLeft/Right\nA/D, Shift+Left/Right\n0\nP or Space\nShift+P\nR\n"
                                       "Esc or Q\nMouse";
constexpr const char* kKeyHelpText = "v_x^d +/-0.1 m/s\nv_y^d +/-0.05 m/s\nheading +/-0.2 rad\nstop (vx = vy = 0)\n"
                                     "push forward 150 N, 0.1 s\npush to the left\nreset to standing\nquit\n"
                                     "left drag rotate, right drag/scroll zoom";

}  // namespace

void RegisterPlay(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("play", "Drive a policy interactively in a MuJoCo window (needs a display)");
  auto a = std::make_shared<PlayArgs>();
  cmd->add_option("--policy", a->policy, "Policy file (JSON)")->required();
  AddPolicyRobotOptions(cmd, &a->robot, &a->no_robot_set);
  cmd->add_option("--terrain", a->terrain, "flat | slope:DEG[:HEADING] | rough:AMPLITUDE:WAVELENGTH[:SEED]");
  cmd->footer(
      "Keys: Up/Down v_x^d +/-0.1 m/s, Left/Right v_y^d +/-0.05 m/s, A/D (or Shift+Left/Right) heading +/-0.2 rad, "
      "0 stop, P or Space push the pelvis forward (150 N, 0.1 s; Shift: to the left), R reset, Esc or Q quit. "
      "Mouse: left drag rotates, right drag or scroll zooms.");
  cmd->callback([a, exit_code] {
    *exit_code = kError;
    // An interactive window is pointless on a virtual display nobody sees, so unlike the
    // video commands there is no xvfb-run fallback.
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') {
      PrintError("cascade play needs a display; use cascade render for a video");
      return;
    }
    std::string error;
    robot::RobotAsset asset;
    policy::Policy policy;
    if (!LoadRobotAndPolicy(a->robot, a->no_robot_set, a->policy, &asset, &policy, &error)) {
      PrintError(error);
      return;
    }
    sim::TerrainSpec terrain;
    if (!a->terrain.empty() && !sim::ParseTerrain(a->terrain, &terrain, &error)) {
      PrintError(error);
      return;
    }
    std::unique_ptr<sim::World> world = sim::World::Create(asset, terrain, &error);
    if (!world) {
      PrintError(error);
      return;
    }
    if (glfwInit() != GLFW_TRUE) {
      PrintError("cascade play needs a display; use cascade render for a video (GLFW could not open the display)");
      return;
    }
    GLFWwindow* window = glfwCreateWindow(1200, 800, ("cascade play: " + asset.description.name).c_str(), nullptr,
                                          nullptr);
    if (!window) {
      PrintError("cannot create an OpenGL window");
      glfwTerminate();
      return;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);

    sim::Simulation sim(*world);
    sim.ResetToStand(0, 0, 0);
    control::CascadeController controller(sim.model(), sim.index(), sim.description(),
                                          control::RegulatorSpecOf(sim.description()), policy);
    rollout::Rollout rollout(sim, controller);
    rollout::FallTerminator fall;
    KeyboardCommand keyboard;
    rollout.AddObserver(&fall);
    rollout.AddObserver(&keyboard);
    PlaySession p;
    p.sim = &sim;
    p.controller = &controller;
    p.rollout = &rollout;
    keyboard.session = &p;
    mjv_defaultCamera(&p.camera);
    mjv_defaultScene(&p.scene);
    mjvOption vis;
    mjv_defaultOption(&vis);
    mjrContext context;
    mjr_defaultContext(&context);
    mjv_makeScene(sim.model(), &p.scene, 4000);
    mjr_makeContext(sim.model(), &context, mjFONTSCALE_150);
    // Follow the base, starting from the side view the videos use.
    p.camera.type = mjCAMERA_TRACKING;
    p.camera.trackbodyid = sim.index().base_body;
    p.camera.distance = 3.0;
    p.camera.azimuth = 90;
    p.camera.elevation = -15;
    ResetSession(&p);

    glfwSetWindowUserPointer(window, &p);
    glfwSetKeyCallback(window, OnKey);
    glfwSetMouseButtonCallback(window, OnMouseButton);
    glfwSetCursorPosCallback(window, OnCursor);
    glfwSetScrollCallback(window, OnScroll);

    using Clock = std::chrono::steady_clock;
    // Real time: each frame simulates up to the wall time elapsed since the (re)start,
    // at most 50 ms of it, so a slow frame slows the robot down instead of piling up.
    Clock::time_point wall0 = Clock::now();
    double sim0 = sim.time();
    while (!glfwWindowShouldClose(window)) {
      if (p.reset_requested) {
        ResetSession(&p);
        wall0 = Clock::now();
        sim0 = sim.time();
      }
      const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
      double target = sim0 + wall;
      if (target - sim.time() > 0.05) {
        sim0 = sim.time() + 0.05 - wall;
        target = sim.time() + 0.05;
      }
      while (!p.fell && sim.time() < target) {
        if (!rollout.Tick()) p.fell = true;
      }
      if (p.fell) {
        wall0 = Clock::now();
        sim0 = sim.time();
      }

      mjrRect viewport = {0, 0, 0, 0};
      glfwGetFramebufferSize(window, &viewport.width, &viewport.height);
      mjv_updateScene(sim.model(), sim.data(), &vis, nullptr, &p.camera, mjCAT_ALL, &p.scene);
      mjr_render(viewport, &p.scene, &context);
      const control::ControllerStatus& s = controller.status();
      const sim::Vec3 f = sim.push_force();
      const sim::Measurements& m = sim.Measure();
      std::string status = fmt::format(
          "{}  t = {:.2f} s  step {}\ncmd vx {:+.2f} vy {:+.2f} heading {:+.2f}\nper-step avg vx {:+.2f} vy {:+.2f}"
          "\nyaw {:+.2f} rad",
          asset.description.name, sim.time(), s.steps, p.command.vx, p.command.vy, p.command.heading,
          s.step_average_x, s.step_average_y, m.rpy[2]);
      if (f[0] != 0 || f[1] != 0) status += fmt::format("\nPUSH {:.0f} N", std::hypot(f[0], f[1], f[2]));
      if (p.fell) status += "\nFELL: press R to reset";
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, status.c_str(), nullptr, &context);
      mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, kKeyHelpTitles, kKeyHelpText, &context);
      glfwSwapBuffers(window);
      glfwPollEvents();
    }
    mjr_freeContext(&context);
    mjv_freeScene(&p.scene);
    glfwDestroyWindow(window);
    glfwTerminate();
    *exit_code = kOk;
  });
}

#else

void RegisterPlay(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("play", "Drive a policy interactively in a MuJoCo window (needs a display)");
  cmd->allow_extras();
  cmd->callback([exit_code] {
    PrintError("cascade play needs a build with video (this one was built with CASCADE_WITH_RENDER=OFF: no "
               "GLFW/OpenGL)");
    *exit_code = kError;
  });
}

#endif

}  // namespace cascade::app
