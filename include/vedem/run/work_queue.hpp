// vedem::run_work_items: independent work items spread over the threads of this process and, in a
// program started by mpirun with more than one rank, over the MPI ranks, with dynamic load
// balancing: rank 0 hands out one item at a time, in the given order (the costly ones first), to
// whichever worker (its own threads or another rank) is free; each answer is gathered on rank 0.
// An item's work returns its result as text (JSON, written by vedem; doubles round-trip exactly),
// so a result is the same whichever rank or thread computed it.
// Without MPI in the build, or with one rank, only the threads of this process work; with one
// thread the items run in order on the calling thread (the serial run).
// MPI: initialized on first use (MPI_THREAD_FUNNELED: only the calling thread of rank 0 and the
// one thread of the other ranks call MPI), finalized at exit. Rank 0's `threads` compute while its
// calling thread dispatches; every other rank computes one item at a time.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace vedem {

// The MPI world of this process: rank 0 of 1 without MPI or when not started by mpirun
// (OMPI_COMM_WORLD_SIZE / PMI_SIZE unset or 1: MPI is then not initialized at all).
struct ProcessWorld {
  int rank = 0;
  int size = 1;
  bool mpi = false;  // MPI initialized (built with MPI and started by mpirun with > 1 rank)
};
const ProcessWorld& process_world();
// true when vedem was built with MPI (VEDEM_HAVE_MPI).
bool mpi_built();
// With MPI initialized: MPI_Abort(code) (an error on one rank must end the others, which may wait
// for it). Otherwise returns.
void abort_world(int code);

// A worker rank (MPI, rank > 0) inside work(i): true once rank 0 asked the running items to stop
// (its stop_requested became true, e.g. SIGTERM to rank 0 only). Probes MPI, so call it only from
// the thread that called run_work_items; false at once on rank 0 and without MPI.
bool stop_requested_by_root();

struct WorkQueueOptions {
  int threads = 1;  // compute threads of rank 0 (>= 1)
  // polled before each hand-out; true: hand out no more items, and (MPI) tell the other ranks
  // (stop_requested_by_root)
  std::function<bool()> stop_requested;
  void validate() const;
};

// Runs work(i) for every i in `order` (each once, unless stopped), on every rank; on rank 0,
// done(i, result) is called on the calling thread as each result arrives (in completion order).
// `work` must not throw (it reports its failures in its result). Returns on every rank when all
// handed-out items are done. The other ranks must call it with the same `order`. An exception
// from `done` stops the hand-out; it is rethrown once the running items have ended.
void run_work_items(const std::vector<std::size_t>& order,
                    const std::function<std::string(std::size_t)>& work,
                    const std::function<void(std::size_t, const std::string&)>& done,
                    const WorkQueueOptions& options);

}  // namespace vedem
