// WorkPool: the threads the decoder's work runs on (stream decoding of
// chain frames, the next frame's stream beside this frame's synthesis,
// synthesis levels, arrays), and the encoder's per frame (a frame's arrays
// and geometry side by side, analysis, syntheses).
//
// Why not OpenMP here: an OpenMP region ends in a barrier that waits for
// every thread of the team, and libgomp's idle threads spin.  Beside a
// busy core (the GUI's render thread, another rank, another job) a team
// thread is descheduled for a whole time slice and every region waits for
// it: a 15.8k-vertex step took 8 ms through the reader with two threads,
// 3 ms with one (docs/BENCHMARKS.md, "Beside a busy core").  Here
//   - idle workers sleep on a condition variable (no spinning);
//   - the caller takes chunks of its own work too, and at the end waits
//     only for chunks a worker has already taken: a worker that was not
//     scheduled in time takes nothing, and the caller finishes alone;
//   - a speculative task (the next frame's stream) that no worker started
//     by the time its result is wanted is dropped, not waited for.
// The hierarchy build keeps OpenMP: it runs alone, before the first frame,
// on large independent batches.
//
// Thread count (codecThreads()): AWC_NUM_THREADS, else OMP_NUM_THREADS,
// else the CPUs this process may run on divided by the MPI ranks on this
// node (mpirun's OMPI_COMM_WORLD_LOCAL_SIZE, MPICH's MPI_LOCALNRANKS,
// MVAPICH's MV2_COMM_WORLD_LOCAL_SIZE, SLURM_NTASKS_PER_NODE), at least 1.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace awc {

// The thread count the environment asks for (see above); read once.
int codecThreads();

class WorkPool {
public:
  // The process's pool, codecThreads() threads with the caller.
  static WorkPool& shared();
  explicit WorkPool(int threads);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }

  // How a loop's chunks go to the threads.
  //   FirstCome: each thread takes the next chunk left; best for a few
  //   uneven tasks (a frame's arrays, blocks), which it balances.
  //   ByThread: one contiguous share per thread, the caller's first; a
  //   thread runs its own share's chunks in order, then helps with the
  //   others'.  Consecutive loops over the same range thus give each thread
  //   about the same part: the synthesis's levels, each reading what the
  //   coarser ones wrote nearby, keep their data in one core's cache.
  enum class Split { FirstCome, ByThread };
  // fn(begin, end) over [0, n) in chunks of at most `grain`, on the caller
  // and idle workers (on the caller alone when n <= grain, the pool has one
  // thread, or the caller is itself a pool worker).  The first
  // exception a chunk throws is rethrown here once every chunk has run.
  void parallelFor(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& fn,
                   Split split = Split::FirstCome);

  struct Job;
  // A task a worker may run while the caller does something else.
  class Speculation {
  public:
    Speculation() = default;
    ~Speculation();
    Speculation(const Speculation&) = delete;
    Speculation& operator=(const Speculation&) = delete;
    // True if the task ran (to completion or to an exception, which it must
    // catch itself); false if no worker had started it, and now none will.
    bool finish();
    // Runs the task on the caller if no worker has started it (true: it
    // ran); false if a worker has it or it already finished or was dropped.
    // A caller that would wait for one task does another's work.
    bool runHere();
    // Whether the task ran to its end (false while it runs or waits).
    bool done() const;

  private:
    friend class WorkPool;
    WorkPool* pool_ = nullptr;
    std::shared_ptr<Job> job_;
  };
  // Offers fn to the workers; without one, fn never runs (finish() false).
  void speculate(std::function<void()> fn, Speculation& handle);

private:
  void workerLoop(int index);
  void enqueue(const std::shared_ptr<Job>& job);
  // Waits until every chunk of the job that was taken has run.  A worker
  // that woke too late to take any holds the job (shared) but is not
  // waited for.
  void waitFor(Job& job);
  std::mutex mu_;
  std::condition_variable work_, done_;
  std::vector<std::shared_ptr<Job>> queue_;  // jobs that may have chunks left
  std::vector<std::thread> workers_;
  bool stop_ = false;
};

} // namespace awc
