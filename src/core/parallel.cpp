#include "nomoto/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <list>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace nomoto {
namespace {

struct Group {
  size_t n = 0;
  const std::function<void(size_t)>* f = nullptr;
  size_t next = 0;  // the next index to claim (under the pool's mutex)
  size_t done = 0;  // indices finished (under the pool's mutex)
  std::exception_ptr error;
};

class Pool {
 public:
  Pool() {
    const size_t workers = parallel_width() - 1;  // the caller is the last
    for (size_t w = 0; w < workers; ++w) threads_.emplace_back([this] { work(); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }

  void run(size_t n, const std::function<void(size_t)>& f) {
    auto g = std::make_shared<Group>();
    g->n = n;
    g->f = &f;
    std::unique_lock<std::mutex> lock(mu_);
    queue_.push_back(g);
    cv_.notify_all();
    while (g->done < g->n) {
      // its own indices first, then anyone's (a nested group's), else wait
      std::shared_ptr<Group> h;
      size_t i = 0;
      if (g->next < g->n) {
        h = g;
        i = h->next++;
      } else if (!claim(&h, &i)) {
        cv_.wait(lock);
        continue;
      }
      execute(h, i, lock);
    }
    queue_.remove(g);
    if (g->error) std::rethrow_exception(g->error);
  }

 private:
  // (under mu_) an unclaimed index of a queued group
  bool claim(std::shared_ptr<Group>* h, size_t* i) {
    for (auto& q : queue_)
      if (q->next < q->n) {
        *h = q;
        *i = q->next++;
        return true;
      }
    return false;
  }
  void execute(const std::shared_ptr<Group>& h, size_t i, std::unique_lock<std::mutex>& lock) {
    lock.unlock();
    std::exception_ptr err;
    try {
      (*h->f)(i);
    } catch (...) {
      err = std::current_exception();
    }
    lock.lock();
    if (err && !h->error) h->error = err;
    if (++h->done == h->n) cv_.notify_all();
  }
  void work() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      std::shared_ptr<Group> h;
      size_t i = 0;
      if (claim(&h, &i)) {
        execute(h, i, lock);
        continue;
      }
      if (stop_) return;
      cv_.wait(lock);
    }
  }

  std::mutex mu_;
  std::condition_variable cv_;
  std::list<std::shared_ptr<Group>> queue_;
  std::vector<std::thread> threads_;
  bool stop_ = false;
};

}  // namespace

size_t parallel_width() { return std::max<size_t>(1, std::thread::hardware_concurrency()); }

void parallel_for(size_t n, const std::function<void(size_t)>& f) {
  if (n == 0) return;
  if (n == 1 || parallel_width() == 1) {  // (no pool needed; the same first-exception rule)
    std::exception_ptr err;
    for (size_t i = 0; i < n; ++i) try {
        f(i);
      } catch (...) {
        if (!err) err = std::current_exception();
      }
    if (err) std::rethrow_exception(err);
    return;
  }
  static Pool pool;  // (started at the first use, joined at exit)
  pool.run(n, f);
}

}  // namespace nomoto
