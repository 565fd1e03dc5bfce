// A bounded FIFO of jobs and the pool of worker threads that runs them. The
// queue knows nothing of remeshing: it calls `run` for each job it pops, so
// tests can drive it with a fake stage.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace nonobtuse::server {

template <typename T>
class WorkQueue {
 public:
  using Run = std::function<void(const std::shared_ptr<T>&)>;
  enum class Push { kAccepted, kFull, kClosed };

  // Starts `workers` threads. `capacity` bounds the jobs waiting (not those running).
  WorkQueue(int workers, size_t capacity, Run run);
  ~WorkQueue();  // stop()
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;

  Push push(std::shared_ptr<T> item);
  // Takes a waiting item out of the queue; false when it is not waiting (running or gone).
  bool remove(const T* item);
  // Refuses new items from now on; waiting and running ones go on.
  void close();
  // Blocks until nothing waits and nothing runs, or until `deadline`; true when idle.
  bool wait_idle(std::chrono::steady_clock::time_point deadline);
  // Closes, takes out what still waits (returned, never run), and joins the
  // workers once the running items return.
  std::vector<std::shared_ptr<T>> stop();

  size_t depth() const;
  size_t running() const;
  size_t capacity() const { return capacity_; }
  size_t workers() const { return threads_.size(); }

 private:
  void work();

  const size_t capacity_;
  const Run run_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<std::shared_ptr<T>> waiting_;
  size_t running_ = 0;
  bool closed_ = false, stopping_ = false;
  std::vector<std::thread> threads_;
};

template <typename T>
WorkQueue<T>::WorkQueue(int workers, size_t capacity, Run run)
    : capacity_(capacity), run_(std::move(run)) {
  threads_.reserve(static_cast<size_t>(workers));
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

template <typename T>
WorkQueue<T>::~WorkQueue() {
  stop();
}

template <typename T>
typename WorkQueue<T>::Push WorkQueue<T>::push(std::shared_ptr<T> item) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return Push::kClosed;
    if (waiting_.size() >= capacity_) return Push::kFull;
    waiting_.push_back(std::move(item));
  }
  wake_.notify_one();
  return Push::kAccepted;
}

template <typename T>
bool WorkQueue<T>::remove(const T* item) {
  std::lock_guard lock(mutex_);
  for (auto it = waiting_.begin(); it != waiting_.end(); ++it) {
    if (it->get() == item) {
      waiting_.erase(it);
      if (waiting_.empty() && running_ == 0) idle_.notify_all();
      return true;
    }
  }
  return false;
}

template <typename T>
void WorkQueue<T>::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
}

template <typename T>
bool WorkQueue<T>::wait_idle(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(mutex_);
  return idle_.wait_until(lock, deadline, [&] { return waiting_.empty() && running_ == 0; });
}

template <typename T>
std::vector<std::shared_ptr<T>> WorkQueue<T>::stop() {
  std::vector<std::shared_ptr<T>> left;
  {
    std::lock_guard lock(mutex_);
    closed_ = stopping_ = true;
    left.assign(waiting_.begin(), waiting_.end());
    waiting_.clear();
  }
  wake_.notify_all();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
  return left;
}

template <typename T>
size_t WorkQueue<T>::depth() const {
  std::lock_guard lock(mutex_);
  return waiting_.size();
}

template <typename T>
size_t WorkQueue<T>::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

template <typename T>
void WorkQueue<T>::work() {
  for (;;) {
    std::shared_ptr<T> item;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
      if (stopping_) return;
      item = std::move(waiting_.front());
      waiting_.pop_front();
      ++running_;
    }
    // `run` owns its errors; one escaping here would otherwise end the process.
    try {
      run_(item);
    } catch (...) {
    }
    {
      std::lock_guard lock(mutex_);
      --running_;
      if (waiting_.empty() && running_ == 0) idle_.notify_all();
    }
  }
}

}  // namespace nonobtuse::server
