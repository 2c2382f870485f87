// cascade: learn, run and evaluate cascade walking controllers for bipeds in MuJoCo.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "cascade/eval/batch.h"
#include "cascade/parallel/cluster.h"
#include "cascade/train/rollout_workers.h"
#include "commands.h"

namespace {

// MuJoCo's default error handler waits for a key press; a CLI must fail fast instead.
void MujocoError(const char* message) {
  std::fprintf(stderr, "cascade: error: MuJoCo: %s\n", message);
  std::exit(cascade::app::kError);
}

// Instabilities are detected through mjData warnings and reported by the caller.
void MujocoWarning(const char*) {}

// A rank other than the leader: serves the leader's training episodes and evaluation runs
// until the leader stops the job (Cluster::Finalize's message, or an empty one).
void ServeTheLeader() {
  cascade::train::EpisodeServer episodes;
  cascade::eval::BatchServer runs;
  for (;;) {
    std::string message;
    cascade::parallel::Cluster::Broadcast(&message);
    if (message.empty() || message[0] == cascade::parallel::kStopMessage) return;
    if (!episodes.Handle(message) && !runs.Handle(message)) {
      cascade::parallel::Cluster::Abort(std::string("an unknown message from rank 0 ('") + message[0] + "')");
    }
  }
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The closest of `names` to `typed`, if it is close enough to be what was meant.
std::string Nearest(const std::string& typed, const std::vector<std::string>& names) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, typed.size() / 3) + 1;
  for (const std::string& name : names) {
    const size_t d = EditDistance(typed, name);
    if (d < best_distance) {
      best = name;
      best_distance = d;
    }
  }
  return best;
}

// " (did you mean 'train'?)" for a mistyped subcommand or option, else "".
std::string Suggestion(const CLI::App& app, int argc, char** argv) {
  if (argc < 2) return "";
  const CLI::App* command = &app;
  int first_option = 1;
  for (int level = 0; level < 2 && first_option < argc; ++level) {
    const std::string word = argv[first_option];
    if (word.rfind("-", 0) == 0) break;
    std::vector<std::string> names;
    const CLI::App* found = nullptr;
    for (const CLI::App* sub : command->get_subcommands([](const CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
      if (sub->get_name() == word) found = sub;
    }
    if (names.empty()) break;
    if (!found) {
      const std::string near = Nearest(word, names);
      return near.empty() ? "" : " (did you mean '" + near + "'?)";
    }
    command = found;
    ++first_option;
  }
  std::vector<std::string> options;
  for (const CLI::Option* o : command->get_options()) {
    for (const std::string& n : o->get_lnames()) options.push_back("--" + n);
  }
  for (int i = first_option; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0) continue;
    word = word.substr(0, word.find('='));
    if (std::find(options.begin(), options.end(), word) != options.end()) continue;
    const std::string near = Nearest(word, options);
    if (!near.empty()) return " (did you mean " + near + " for " + word + "?)";
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  // In an MPI job (mpirun -n K cascade train|report ...) rank 0 runs the command and the
  // other ranks run its episodes or evaluation runs; the job ends when rank 0 does.
  cascade::parallel::Cluster::Init(&argc, &argv);
  struct LeaveCluster {
    ~LeaveCluster() { cascade::parallel::Cluster::Finalize(); }
  } leave_cluster;
  mju_user_error = MujocoError;
  mju_user_warning = MujocoWarning;
  // Past a file size limit, a write should fail (EFBIG) and be reported like a full disk,
  // not kill the process with a half-written .part left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  if (!cascade::parallel::Cluster::leader()) {
    ServeTheLeader();
    return cascade::app::kOk;
  }
  const std::string command = argc > 1 ? argv[1] : "";
  if (cascade::parallel::Cluster::size() > 1 && command != "train" && command != "report") {
    // Only training and the report spread their work over the ranks; anything else would
    // run on rank 0 while the others wait.
    std::fprintf(stderr, "cascade: error: under mpirun only 'cascade train' and 'cascade report' use the ranks; run "
                         "'%s' without mpirun\n", argc > 1 ? argv[1] : "cascade");
    return cascade::app::kError;
  }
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
  cascade::app::RegisterRobot(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "cascade: error: %s%s (see 'cascade --help')\n", e.what(), Suggestion(app, argc, argv).c_str());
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
