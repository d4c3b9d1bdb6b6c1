#include "parallel/WorkPool.h"

#include <sched.h>

#include <algorithm>
#include <cstdlib>

namespace awc {
namespace {

thread_local int tWorkerIndex = 0;  // 0: not a pool worker; k >= 1: the pool's worker k
// The shared pool, and whether it has been destroyed (at exit, in reverse
// order of construction): a decoder destroyed after it, one held in a
// static, may still hold a speculation it started, which finish() must
// then drop without touching the pool.  Constant-initialized, so alive
// through every static destructor.
std::atomic<const WorkPool*> gSharedPool{nullptr};
std::atomic<bool> gSharedPoolGone{false};

// A positive integer from the environment (OMP_NUM_THREADS may be a list:
// its first entry), or 0.
int envCount(const char* name) {
  const char* s = std::getenv(name);
  if (!s || !*s) return 0;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  return end != s && v > 0 && v <= 1024 ? int(v) : 0;
}

int cpusAvailable() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  return std::max(1, int(std::thread::hardware_concurrency()));
}

} // namespace

int codecThreads() {
  static const int n = [] {
    if (int v = envCount("AWC_NUM_THREADS")) return v;
    if (int v = envCount("OMP_NUM_THREADS")) return v;
    int ranks = 1;
    for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "MV2_COMM_WORLD_LOCAL_SIZE",
                             "SLURM_NTASKS_PER_NODE"})
      if (int v = envCount(name)) {
        ranks = v;
        break;
      }
    return std::max(1, cpusAvailable() / ranks);
  }();
  return n;
}

// A job's chunks are split into shares (one, or one per thread: Split);
// thread k (the caller is 0) claims the chunks of share k mod shares from
// its front, then those left in the other shares.  `run` is called only
// for a claimed chunk, so it may refer to the caller's stack: the caller
// returns only after every claimed chunk has run.
//   Why shares for the synthesis: it runs level after level, and a level
// reads what the coarser ones wrote nearby.  With one counter the threads
// took alternate chunks, so which thread wrote a region changed from level
// to level and half the reads came from the other core's cache: a
// million-vertex synthesis took 42 ms on two threads against 46 ms on one.
// With a share per thread each thread keeps (about) the same region from
// level to level (25 ms; docs/BENCHMARKS.md).
struct WorkPool::Job {
  struct Share {
    int64_t begin = 0, end = 0;
    std::atomic<int64_t> next{0};
  };
  std::function<void(int64_t)> run;  // chunk c
  int64_t chunks = 0;
  std::vector<Share> shares;
  int64_t finished = 0;  // chunks run, under mu_
  std::exception_ptr error;
  std::mutex errorMu;

  Job(int64_t numChunks, int numShares) : chunks(numChunks), shares(size_t(std::max(1, numShares))) {
    const int64_t S = int64_t(shares.size());
    for (int64_t k = 0; k < S; ++k) {
      shares[size_t(k)].begin = numChunks * k / S;
      shares[size_t(k)].end = numChunks * (k + 1) / S;
      shares[size_t(k)].next = shares[size_t(k)].begin;
    }
  }
  // A one-chunk job (a speculation) taken by the caller before any worker:
  // false if a worker, or an earlier claim, has it.
  bool claim() {
    int64_t expected = 0;
    return shares[0].next.compare_exchange_strong(expected, 1);
  }
  // Chunks claimed so far (every one once each share's `next` passed its end).
  int64_t taken() const {
    int64_t t = 0;
    for (const Share& s : shares) t += std::min(s.next.load(), s.end) - s.begin;
    return t;
  }
  // Takes and runs chunks, its own share's first, until none is left;
  // returns how many it ran.
  int64_t drain(int thread) {
    int64_t ran = 0;
    const size_t S = shares.size();
    for (size_t j = 0; j < S; ++j) {
      Share& s = shares[(size_t(thread) + j) % S];
      for (int64_t c; (c = s.next.fetch_add(1)) < s.end; ++ran) {
        try {
          run(c);
        } catch (...) {
          std::lock_guard<std::mutex> g(errorMu);
          if (!error) error = std::current_exception();
        }
      }
    }
    return ran;
  }
};

WorkPool& WorkPool::shared() {
  static WorkPool pool(codecThreads());
  static const bool registered = (gSharedPool.store(&pool), true);
  (void)registered;
  return pool;
}

WorkPool::WorkPool(int threads) {
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { workerLoop(k); });
}

WorkPool::~WorkPool() {
  {
    std::lock_guard<std::mutex> g(mu_);
    stop_ = true;
  }
  work_.notify_all();
  for (std::thread& t : workers_) t.join();
  // Joined: a worker finishes the job it runs before it leaves, so no task
  // runs any more.
  if (gSharedPool.load() == this) gSharedPoolGone.store(true);
}

void WorkPool::workerLoop(int index) {
  tWorkerIndex = index;
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    work_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    std::shared_ptr<Job> job = queue_.front();
    // Every chunk is (about to be) taken: no other worker needs to look.
    queue_.erase(queue_.begin());
    lock.unlock();
    const int64_t ran = job->drain(tWorkerIndex);
    lock.lock();
    if (ran > 0) {
      job->finished += ran;
      done_.notify_all();
    }
  }
}

void WorkPool::enqueue(const std::shared_ptr<Job>& job) {
  {
    std::lock_guard<std::mutex> g(mu_);
    queue_.push_back(job);
  }
  work_.notify_one();
}

void WorkPool::waitFor(Job& job) {
  std::unique_lock<std::mutex> lock(mu_);
  // Taken chunks: all of them once every share's `next` passed its end.
  const int64_t taken = job.taken();
  done_.wait(lock, [&] { return job.finished >= taken; });
  // Copies no worker picked up: nobody needs to.
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](const auto& p) { return p.get() == &job; }),
               queue_.end());
}

void WorkPool::parallelFor(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& fn,
                           Split split) {
  if (n <= 0) return;
  grain = std::max<int64_t>(1, grain);
  if (n <= grain || workers_.empty() || tWorkerIndex > 0) {
    for (int64_t b = 0; b < n; b += grain) fn(b, std::min(n, b + grain));
    return;
  }
  auto job = std::make_shared<Job>((n + grain - 1) / grain, split == Split::ByThread ? threads() : 1);
  job->run = [&fn, n, grain](int64_t c) { fn(c * grain, std::min(n, (c + 1) * grain)); };
  // One job, offered to every worker (each takes chunks until none is left).
  {
    std::lock_guard<std::mutex> g(mu_);
    for (size_t k = 0; k < workers_.size(); ++k) queue_.push_back(job);
  }
  work_.notify_all();
  const int64_t ran = job->drain(0);
  {
    std::lock_guard<std::mutex> g(mu_);
    job->finished += ran;
  }
  waitFor(*job);
  if (job->error) std::rethrow_exception(job->error);
}

void WorkPool::speculate(std::function<void()> fn, Speculation& handle) {
  handle.finish();
  if (workers_.empty() || tWorkerIndex > 0) return;  // nobody to run it: finish() says false
  handle.pool_ = this;
  handle.job_ = std::make_shared<Job>(1, 1);
  Job& job = *handle.job_;
  job.run = [f = std::move(fn)](int64_t) { f(); };
  enqueue(handle.job_);
}

bool WorkPool::Speculation::finish() {
  if (!job_) return false;
  if (gSharedPoolGone.load() && pool_ == gSharedPool.load()) {  // at exit, the pool gone: nothing runs
    job_.reset();
    return false;
  }
  Job& job = *job_;
  // Not started: claim it so that no worker will.
  const bool dropped = job.claim();
  if (dropped) {  // the claim counts as its run: nothing to wait for
    std::lock_guard<std::mutex> g(pool_->mu_);
    job.finished = 1;
  }
  pool_->waitFor(job);
  job_.reset();
  return !dropped;
}

bool WorkPool::Speculation::runHere() {
  if (!job_) return false;
  Job& job = *job_;
  if (!job.claim()) return false;
  try {
    job.run(0);  // the task must catch what it throws; if it does not, it is dropped here
  } catch (...) {
  }
  std::lock_guard<std::mutex> g(pool_->mu_);
  job.finished = 1;
  return true;
}

bool WorkPool::Speculation::done() const {
  if (!job_) return true;
  std::lock_guard<std::mutex> g(pool_->mu_);
  return job_->finished >= 1;
}

WorkPool::Speculation::~Speculation() { finish(); }

} // namespace awc
