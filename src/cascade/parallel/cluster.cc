#include "cascade/parallel/cluster.h"

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <string>

#ifdef CASCADE_WITH_MPI
#include <mpi.h>
#endif

namespace cascade::parallel {
namespace {

int g_rank = 0;
int g_size = 1;
[[maybe_unused]] bool g_joined = false;  // MPI_Init was called (only in an MPI build).

// Launched by mpirun (Open MPI, or a PMI launcher such as srun)? A plain `cascade` run
// never initialises MPI, so it needs no MPI runtime and starts as fast as ever.
bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(name)) return true;
  }
  return false;
}

}  // namespace

void Cluster::Init(int* argc, char*** argv) {
#ifdef CASCADE_WITH_MPI
  if (g_joined || !LaunchedByMpi()) return;
  MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_joined = true;
#else
  (void)argc;
  (void)argv;
  // K copies of one command would all write its folder: refuse rather than race.
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (LaunchedByMpi() && !(size && std::string(size) == "1")) {
    std::fprintf(stderr,
                 "cascade: error: this cascade was built without MPI (CASCADE_WITH_MPI=OFF): run it "
                 "without mpirun, or build it with MPI\n");
    std::exit(1);
  }
#endif
}

void Cluster::Finalize() {
#ifdef CASCADE_WITH_MPI
  if (!g_joined) return;
  if (g_rank == 0 && g_size > 1) {
    std::string stop(1, kStopMessage);
    Broadcast(&stop);
  }
  MPI_Finalize();
  g_joined = false;
#endif
}

int Cluster::rank() { return g_rank; }
int Cluster::size() { return g_size; }

void Cluster::Broadcast(std::string* bytes) {
#ifdef CASCADE_WITH_MPI
  if (g_size <= 1) return;
  // MPI counts are ints: a message past 2 GiB would be cut short, not sent.
  if (g_rank == 0 && bytes->size() > static_cast<size_t>(INT_MAX)) {
    Abort("a message of " + std::to_string(bytes->size()) + " bytes exceeds MPI's 2 GiB limit");
  }
  unsigned long long n = bytes->size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  bytes->resize(n);
  MPI_Bcast(bytes->data(), static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD);
#else
  (void)bytes;
#endif
}

void Cluster::Gather(const std::string& mine, std::vector<std::string>* all) {
#ifdef CASCADE_WITH_MPI
  if (g_size > 1) {
    if (mine.size() > static_cast<size_t>(INT_MAX)) {
      Abort("results of " + std::to_string(mine.size()) + " bytes exceed MPI's 2 GiB limit");
    }
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<size_t>(g_size)), offsets(static_cast<size_t>(g_size));
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string joined;
    if (g_rank == 0) {
      long long total = 0;
      for (size_t r = 0; r < counts.size(); ++r) {
        if (total > INT_MAX - counts[r]) Abort("the ranks' results together exceed MPI's 2 GiB limit");
        offsets[r] = static_cast<int>(total);
        total += counts[r];
      }
      joined.resize(static_cast<size_t>(total));
    }
    MPI_Gatherv(mine.data(), n, MPI_BYTE, joined.data(), counts.data(), offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
    if (g_rank == 0) {
      all->assign(static_cast<size_t>(g_size), "");
      for (size_t r = 0; r < counts.size(); ++r) {
        (*all)[r] = joined.substr(static_cast<size_t>(offsets[r]), static_cast<size_t>(counts[r]));
      }
    }
    return;
  }
#endif
  *all = {mine};
}

void Cluster::Abort(const std::string& message) {
  std::fprintf(stderr, "cascade: error: rank %d of %d: %s\n", g_rank, g_size, message.c_str());
  std::fflush(stderr);
#ifdef CASCADE_WITH_MPI
  if (g_joined) MPI_Abort(MPI_COMM_WORLD, 1);
#endif
  std::exit(1);
}

void Cluster::Share(size_t jobs, int rank, int ranks, size_t* begin, size_t* end) {
  const size_t r = static_cast<size_t>(rank), k = static_cast<size_t>(ranks > 0 ? ranks : 1);
  *begin = jobs * r / k;
  *end = jobs * (r + 1) / k;
}

}  // namespace cascade::parallel
