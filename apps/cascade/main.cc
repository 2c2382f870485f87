// cascade: learn, run and evaluate cascade walking controllers for bipeds in MuJoCo.
#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>

#include "commands.h"

namespace {

// MuJoCo's default error handler waits for a key press; a CLI must fail fast instead.
void MujocoError(const char* message) {
  std::fprintf(stderr, "cascade: error: MuJoCo: %s\n", message);
  std::exit(cascade::app::kError);
}

// Instabilities are detected through mjData warnings and reported by the caller.
void MujocoWarning(const char*) {}

}  // namespace

int main(int argc, char** argv) {
  mju_user_error = MujocoError;
  mju_user_warning = MujocoWarning;
  CLI::App app{"cascade: learn robust velocity-commanded walking controllers for bipeds (MuJoCo)"};
  app.set_version_flag("--version", std::string("cascade ") + CASCADE_VERSION + " (MuJoCo " + mj_versionString() + ")");
  app.require_subcommand(1);
  cascade::app::SetCommandLine(argc, argv);
  int exit_code = cascade::app::kOk;
  cascade::app::RegisterInfo(app, &exit_code);
  cascade::app::RegisterStand(app, &exit_code);
  cascade::app::RegisterPool(app, &exit_code);
  cascade::app::RegisterBench(app, &exit_code);
  cascade::app::RegisterRun(app, &exit_code);
  cascade::app::RegisterPolicy(app, &exit_code);
  cascade::app::RegisterTrain(app, &exit_code);
  cascade::app::RegisterEval(app, &exit_code);
  cascade::app::RegisterReport(app, &exit_code);
  cascade::app::RegisterRender(app, &exit_code);
  cascade::app::RegisterPlay(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "cascade: error: %s (see 'cascade --help')\n", e.what());
    return cascade::app::kError;
  } catch (const std::bad_alloc&) {
    // Sizes are checked against bounds before anything large is allocated; this is the
    // last line for what the bounds let through.
    std::fprintf(stderr, "cascade: error: out of memory (a size in the config or on the command line is too large "
                         "for this machine)\n");
    return cascade::app::kError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cascade: error: %s\n", e.what());
    return cascade::app::kError;
  }
  return exit_code;
}
