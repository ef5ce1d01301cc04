// run_work_items: threads and MPI ranks (work_queue.hpp).
#include "vedem/run/work_queue.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#ifdef VEDEM_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only (the C++ bindings need libmpi_cxx)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include "vedem/core/error.hpp"

namespace vedem {

namespace {

int env_int(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : 0;
}

// Message tags: a worker rank asks for an item (kReady, empty) or returns one (kResult: the item
// index as 8 bytes, then the text); rank 0 answers with kItem (index) or kStop. When the run is
// asked to stop, rank 0 sends kHalt (empty) once to every worker rank still working.
#ifdef VEDEM_HAVE_MPI
constexpr int kReady = 1, kResult = 2, kItem = 3, kStop = 4, kHalt = 5;
bool g_halted = false;  // a worker rank: kHalt received (only its calling thread touches it)

void finalize_mpi() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}
#endif

ProcessWorld make_world() {
  ProcessWorld w;
  const int launched = std::max(env_int("OMPI_COMM_WORLD_SIZE"), env_int("PMI_SIZE"));
#ifdef VEDEM_HAVE_MPI
  if (launched > 1) {
    int provided = 0;
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      throw Error("MPI_Init_thread failed");
    if (provided < MPI_THREAD_FUNNELED) throw Error("MPI does not provide MPI_THREAD_FUNNELED");
    std::atexit(&finalize_mpi);
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    w.mpi = true;
  }
#else
  if (launched > 1)
    throw Error("vedem was built without MPI but started with " + std::to_string(launched) +
                " ranks (every rank would run the whole job); rebuild with MPI (libopenmpi-dev) or "
                "run one process");
#endif
  return w;
}

// The items of rank 0's own threads, and their results for the calling thread.
struct LocalPool {
  std::mutex m;
  std::condition_variable cv;
  std::deque<std::pair<std::size_t, std::string>> results;
};

}  // namespace

bool mpi_built() {
#ifdef VEDEM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void abort_world(int code) {
#ifdef VEDEM_HAVE_MPI
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

const ProcessWorld& process_world() {
  static const ProcessWorld w = make_world();
  return w;
}

bool stop_requested_by_root() {
#ifdef VEDEM_HAVE_MPI
  const ProcessWorld& world = process_world();
  if (!world.mpi || world.rank == 0) return false;
  if (!g_halted) {
    int flag = 0;
    MPI_Iprobe(0, kHalt, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
    if (flag) {
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kHalt, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      g_halted = true;
    }
  }
  return g_halted;
#else
  return false;
#endif
}

void WorkQueueOptions::validate() const {
  if (threads < 1 || threads > 4096)
    throw Error("threads = " + std::to_string(threads) + " must be in [1, 4096]");
}

void run_work_items(const std::vector<std::size_t>& order,
                    const std::function<std::string(std::size_t)>& work,
                    const std::function<void(std::size_t, const std::string&)>& done,
                    const WorkQueueOptions& opt) {
  opt.validate();
  const ProcessWorld& world = process_world();
  auto stopping = [&] { return opt.stop_requested && opt.stop_requested(); };

#ifdef VEDEM_HAVE_MPI
  if (world.mpi && world.rank != 0) {  // a worker rank: ask, compute, answer, until told to stop
    MPI_Send(nullptr, 0, MPI_CHAR, 0, kReady, MPI_COMM_WORLD);
    for (;;) {
      long long index = -1;
      MPI_Status st;
      MPI_Recv(&index, 1, MPI_LONG_LONG, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
      if (st.MPI_TAG == kStop) return;
      if (st.MPI_TAG == kHalt) {  // arrived between items: the answer to the next request is kStop
        g_halted = true;
        continue;
      }
      const std::string text = work(static_cast<std::size_t>(index));
      std::string msg(8, '\0');
      std::memcpy(&msg[0], &index, 8);
      msg += text;
      MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD);
    }
  }
#endif

  if (world.size == 1 && opt.threads == 1) {  // the serial run
    for (std::size_t i : order) {
      if (stopping()) return;
      done(i, work(i));
    }
    return;
  }

  // Rank 0: hand-out under one lock, shared by the local threads and the other ranks.
  std::mutex hand_m;
  std::size_t next = 0;
  std::exception_ptr
      failure;  // from done(): no more hand-outs, the running items end, then rethrown
  auto hand_out = [&](std::size_t* item) {
    std::lock_guard<std::mutex> g(hand_m);
    if (next >= order.size() || stopping() || failure) return false;
    *item = order[next++];
    return true;
  };
  auto deliver = [&](std::size_t i, const std::string& text) {
    if (failure) return;
    try {
      done(i, text);
    } catch (...) {
      std::lock_guard<std::mutex> g(hand_m);
      failure = std::current_exception();
    }
  };
  LocalPool pool;
  int running_threads = opt.threads;
  std::vector<std::thread> threads;
  for (int k = 0; k < opt.threads; ++k)
    threads.emplace_back([&] {
      std::size_t i = 0;
      while (hand_out(&i)) {
        std::string r = work(i);
        std::lock_guard<std::mutex> g(pool.m);
        pool.results.emplace_back(i, std::move(r));
        pool.cv.notify_one();
      }
      std::lock_guard<std::mutex> g(pool.m);
      --running_threads;
      pool.cv.notify_one();
    });

  int remote_running = world.size - 1;  // ranks not yet told to stop
#ifdef VEDEM_HAVE_MPI
  std::vector<char> told_stop(static_cast<std::size_t>(world.size), 0);
  bool halt_sent = false;
#endif
  for (;;) {
    bool busy = false;
    {  // results of the local threads
      std::unique_lock<std::mutex> g(pool.m);
      while (!pool.results.empty()) {
        auto r = std::move(pool.results.front());
        pool.results.pop_front();
        g.unlock();
        deliver(r.first, r.second);
        g.lock();
        busy = true;
      }
      if (running_threads == 0 && remote_running == 0) break;
    }
#ifdef VEDEM_HAVE_MPI
    if (world.mpi && remote_running > 0 && !halt_sent && stopping()) {
      // Stop requested here: ask the items running on the other ranks to stop too (they may not
      // have seen the signal: it was sent to this process only).
      for (int r = 1; r < world.size; ++r)
        if (!told_stop[static_cast<std::size_t>(r)])
          MPI_Send(nullptr, 0, MPI_CHAR, r, kHalt, MPI_COMM_WORLD);
      halt_sent = true;
    }
    if (world.mpi && remote_running > 0) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        busy = true;
        int bytes = 0;
        MPI_Get_count(&st, MPI_CHAR, &bytes);
        std::string msg(static_cast<std::size_t>(bytes), '\0');
        MPI_Recv(bytes ? &msg[0] : nullptr, bytes, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (st.MPI_TAG == kResult) {
          long long index = 0;
          std::memcpy(&index, msg.data(), 8);
          deliver(static_cast<std::size_t>(index), msg.substr(8));
        }
        std::size_t item = 0;
        if (hand_out(&item)) {
          long long index = static_cast<long long>(item);
          MPI_Send(&index, 1, MPI_LONG_LONG, st.MPI_SOURCE, kItem, MPI_COMM_WORLD);
        } else {
          long long none = -1;
          MPI_Send(&none, 1, MPI_LONG_LONG, st.MPI_SOURCE, kStop, MPI_COMM_WORLD);
          told_stop[static_cast<std::size_t>(st.MPI_SOURCE)] = 1;
          --remote_running;
        }
      }
    }
#endif
    if (!busy) {
      std::unique_lock<std::mutex> g(pool.m);
      pool.cv.wait_for(g, std::chrono::milliseconds(world.mpi ? 1 : 50), [&] {
        return !pool.results.empty() || (!world.mpi && running_threads == 0);
      });
    }
  }
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace vedem
