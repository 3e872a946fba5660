#include "strata/distributed/mpi.h"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#if STRATA_WITH_MPI
#include <mpi.h>
#endif

namespace strata::mpi {

bool launchedAsOneOfMany() {
  // Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE; MPICH's and PMI launchers PMI_SIZE.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name); v && std::atoi(v) > 1) return true;
  return false;
}

#if STRATA_WITH_MPI

namespace {
// A rank waiting for a message sleeps this long between looks: far below a tile's time.
constexpr auto kPollInterval = std::chrono::microseconds(200);
bool initialised = false;
}  // namespace

void init() {
  if (initialised) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (provided < MPI_THREAD_FUNNELED)
    throw std::runtime_error("the MPI library does not allow threads beside MPI's main thread");
  initialised = true;
}

void finalize() {
  if (initialised) MPI_Finalize();
  initialised = false;
}

int rank() {
  int r = 0;
  if (initialised) MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int size() {
  int n = 1;
  if (initialised) MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

namespace {
// Waits for `request` with short sleeps: MPI's own waits (and its blocking calls) spin.
void await(MPI_Request& request) {
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(kPollInterval);
  }
}

Message receiveProbed(const MPI_Status& status) {
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  Message m{status.MPI_SOURCE, status.MPI_TAG, std::vector<char>(size_t(count))};
  MPI_Request request;
  MPI_Irecv(m.bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
            &request);
  await(request);
  return m;
}
}  // namespace

// Not MPI_Send: a blocking send of a large message spins on its core until the receiver takes it
// (rank 0 does between its own tiles), which cost a two-rank render 60 % more CPU time.
void send(int to, int tag, const std::vector<char>& bytes) {
  MPI_Request request;
  MPI_Isend(bytes.data(), int(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &request);
  await(request);
}

std::optional<Message> poll() {
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
  if (!flag) return std::nullopt;
  return receiveProbed(status);
}

Message receive(int from) {
  for (;;) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(from == kAnyRank ? MPI_ANY_SOURCE : from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag,
               &status);
    if (flag) return receiveProbed(status);
    std::this_thread::sleep_for(kPollInterval);
  }
}

void broadcast(std::vector<char>& bytes, int root) {
  unsigned long long n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  bytes.resize(size_t(n));
  MPI_Bcast(bytes.data(), int(n), MPI_BYTE, root, MPI_COMM_WORLD);
}

#else  // one process: nothing to talk to

void init() {
  throw std::runtime_error(
      "started by mpirun as one of several processes, but this strata was built without MPI "
      "(install libopenmpi-dev and rebuild)");
}
void finalize() {}
int rank() { return 0; }
int size() { return 1; }
void send(int, int, const std::vector<char>&) { throw std::logic_error("no MPI"); }
std::optional<Message> poll() { return std::nullopt; }
Message receive(int) { throw std::logic_error("no MPI"); }
void broadcast(std::vector<char>&, int) {}

#endif

}  // namespace strata::mpi
