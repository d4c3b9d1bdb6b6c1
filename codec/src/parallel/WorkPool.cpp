#include "parallel/WorkPool.h"

#include <sched.h>

#include <algorithm>
#include <cstdlib>

namespace awc {
namespace {

thread_local bool tInWorker = false;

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

// Chunks are claimed from `next`; `run` is called only for a claimed chunk,
// so it may refer to the caller's stack: the caller returns only after
// every claimed chunk has run.
struct WorkPool::Job {
  std::function<void(int64_t)> run;  // chunk c
  int64_t chunks = 0;
  std::atomic<int64_t> next{0};
  int64_t finished = 0;  // chunks run, under mu_
  std::exception_ptr error;
  std::mutex errorMu;

  // Takes and runs chunks until none is left; returns how many it ran.
  int64_t drain() {
    int64_t ran = 0;
    for (int64_t c; (c = next.fetch_add(1)) < chunks; ++ran) {
      try {
        run(c);
      } catch (...) {
        std::lock_guard<std::mutex> g(errorMu);
        if (!error) error = std::current_exception();
      }
    }
    return ran;
  }
};

WorkPool& WorkPool::shared() {
  static WorkPool pool(codecThreads());
  return pool;
}

WorkPool::WorkPool(int threads) {
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this] { workerLoop(); });
}

WorkPool::~WorkPool() {
  {
    std::lock_guard<std::mutex> g(mu_);
    stop_ = true;
  }
  work_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void WorkPool::workerLoop() {
  tInWorker = true;
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    work_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    std::shared_ptr<Job> job = queue_.front();
    // Every chunk is (about to be) taken: no other worker needs to look.
    queue_.erase(queue_.begin());
    lock.unlock();
    const int64_t ran = job->drain();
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
  // Taken chunks: all of them once `next` passed the end.
  const int64_t taken = std::min(job.next.load(), job.chunks);
  done_.wait(lock, [&] { return job.finished >= taken; });
  // Copies no worker picked up: nobody needs to.
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(), [&](const auto& p) { return p.get() == &job; }),
               queue_.end());
}

void WorkPool::parallelFor(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& fn) {
  if (n <= 0) return;
  grain = std::max<int64_t>(1, grain);
  if (n <= grain || workers_.empty() || tInWorker) {
    for (int64_t b = 0; b < n; b += grain) fn(b, std::min(n, b + grain));
    return;
  }
  auto job = std::make_shared<Job>();
  job->chunks = (n + grain - 1) / grain;
  job->run = [&fn, n, grain](int64_t c) { fn(c * grain, std::min(n, (c + 1) * grain)); };
  // One job, offered to every worker (each takes chunks until none is left).
  {
    std::lock_guard<std::mutex> g(mu_);
    for (size_t k = 0; k < workers_.size(); ++k) queue_.push_back(job);
  }
  work_.notify_all();
  const int64_t ran = job->drain();
  {
    std::lock_guard<std::mutex> g(mu_);
    job->finished += ran;
  }
  waitFor(*job);
  if (job->error) std::rethrow_exception(job->error);
}

void WorkPool::speculate(std::function<void()> fn, Speculation& handle) {
  handle.finish();
  if (workers_.empty() || tInWorker) return;  // nobody to run it: finish() says false
  handle.pool_ = this;
  handle.job_ = std::make_shared<Job>();
  Job& job = *handle.job_;
  job.chunks = 1;
  job.run = [f = std::move(fn)](int64_t) { f(); };
  enqueue(handle.job_);
}

bool WorkPool::Speculation::finish() {
  if (!job_) return false;
  Job& job = *job_;
  int64_t expected = 0;
  // Not started: claim it so that no worker will.
  const bool dropped = job.next.compare_exchange_strong(expected, 1);
  if (dropped) {  // the claim counts as its run: nothing to wait for
    std::lock_guard<std::mutex> g(pool_->mu_);
    job.finished = 1;
  }
  pool_->waitFor(job);
  job_.reset();
  return !dropped;
}

WorkPool::Speculation::~Speculation() { finish(); }

} // namespace awc
