// WorkShelf: work buffers lent to the thread that codes or decodes one
// array's entry and given back after it, kept for the next entry.  A thread
// holds at most one at a time, so the shelf holds about one per thread,
// each grown to the largest entry it served and staying faulted in from
// frame to frame.  The encoder and each decoder segment own theirs, so the
// buffers go with them: per-thread (thread_local) buffers would outlive a
// closed file for the life of the pool's threads, hundreds of megabytes
// at a million vertices in a long ParaView session.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

namespace awc {

template <class Work>
class WorkShelf {
public:
  // One entry's loan; without a shelf, buffers of its own for this entry.
  class Loan {
  public:
    explicit Loan(WorkShelf* shelf) : shelf_(shelf), work_(shelf ? shelf->take() : std::make_unique<Work>()) {}
    ~Loan() {
      if (shelf_) shelf_->give(std::move(work_));
    }
    Loan(const Loan&) = delete;
    Loan& operator=(const Loan&) = delete;
    Work& operator*() const { return *work_; }
    Work* operator->() const { return work_.get(); }

  private:
    WorkShelf* shelf_;
    std::unique_ptr<Work> work_;
  };

private:
  std::unique_ptr<Work> take() {
    std::lock_guard<std::mutex> g(mu_);
    if (free_.empty()) return std::make_unique<Work>();
    std::unique_ptr<Work> w = std::move(free_.back());
    free_.pop_back();
    return w;
  }
  void give(std::unique_ptr<Work> w) {
    std::lock_guard<std::mutex> g(mu_);
    free_.push_back(std::move(w));
  }
  std::mutex mu_;
  std::vector<std::unique_ptr<Work>> free_;
};

} // namespace awc
