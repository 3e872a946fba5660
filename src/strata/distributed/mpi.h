// The processes of an `mpirun -n K strata …` job, behind one file: every MPI call is in mpi.cpp,
// which is built with MPI when CMake finds it (STRATA_WITH_MPI) and otherwise knows one process.
// Only the main thread calls these (MPI_THREAD_FUNNELED): the renderers' threads never do.
#pragma once

#include <optional>
#include <vector>

namespace strata::mpi {

// Whether mpirun started this process as one of several (its environment says so). strata
// initialises MPI only then, so a plain `strata render` never starts MPI.
bool launchedAsOneOfMany();
// MPI_Init_thread (once); then rank() and size() are the job's.
void init();
// MPI_Finalize, after a command that succeeded on every rank (an error exits without it, and
// mpirun then ends the whole job with that exit code).
void finalize();
int rank();  // 0 without MPI
int size();  // 1 without MPI

struct Message {
  int from = 0, tag = 0;
  std::vector<char> bytes;
};
// Returns once `bytes` may be reused, waiting with short sleeps (as receive does).
void send(int to, int tag, const std::vector<char>& bytes);
// The next message from any rank, if one has arrived.
std::optional<Message> poll();
inline constexpr int kAnyRank = -1;
// The next message from `from` (or kAnyRank), waiting for it with short sleeps rather than MPI's
// busy wait, so a waiting rank leaves its core to the renderers.
Message receive(int from);
// `bytes` of rank `root`, on every rank.
void broadcast(std::vector<char>& bytes, int root);

}  // namespace strata::mpi
