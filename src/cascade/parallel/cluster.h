// The processes of an MPI job (`mpirun -n K cascade ...`), or this process alone. Rank 0
// leads: it runs the command; the other ranks serve it (train/rollout_workers.h,
// eval/batch.h) and write nothing. Without mpirun, or in a build without MPI
// (CASCADE_WITH_MPI off), the cluster is this one process and no MPI call is made.
#pragma once

#include <string>
#include <vector>

namespace cascade::parallel {

/// The first byte of the leader's "stop" message (Finalize), which ends the serving ranks.
inline constexpr char kStopMessage = 'Q';

class Cluster {
 public:
  /// Joins the MPI job when launched by mpirun (its environment says so), else a cluster
  /// of one. Call once, first thing in main.
  static void Init(int* argc, char*** argv);
  /// Leaves the job; the leader first tells the serving ranks to stop. Call once at exit.
  static void Finalize();

  static int rank();
  static int size();
  static bool leader() { return rank() == 0; }

  /// The leader's `bytes` to every rank (on the others, `bytes` is replaced).
  static void Broadcast(std::string* bytes);
  /// Every rank's `mine`, at the leader: (*all)[r] is rank r's (elsewhere `all` is untouched).
  static void Gather(const std::string& mine, std::vector<std::string>* all);
  /// Ends every rank of the job at once, after printing `message` (a rank that cannot go on
  /// must not leave the others waiting).
  [[noreturn]] static void Abort(const std::string& message);

  /// The jobs [begin, end) of `jobs` that rank `rank` of `ranks` runs: contiguous and as
  /// even as possible (a count that is not a multiple of the ranks works).
  static void Share(size_t jobs, int rank, int ranks, size_t* begin, size_t* end);
};

}  // namespace cascade::parallel
