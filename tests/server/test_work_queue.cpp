// WorkQueue with a fake stage: bounded capacity, FIFO order, removal of
// waiting items, close/drain/stop, and a stage that throws.
#include "jobs/job_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>

namespace nonobtuse::server {
namespace {

using namespace std::chrono_literals;

struct Item {
  int id;
};

// A stage that blocks until released, so tests decide when work finishes.
class Gate {
 public:
  void wait() {
    std::unique_lock lock(m_);
    ++waiting_;
    cv_.notify_all();
    cv_.wait(lock, [&] { return open_; });
  }
  void open() {
    std::lock_guard lock(m_);
    open_ = true;
    cv_.notify_all();
  }
  bool wait_for_waiters(int n) {
    std::unique_lock lock(m_);
    return cv_.wait_for(lock, 5s, [&] { return waiting_ >= n; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = false;
  int waiting_ = 0;
};

TEST(WorkQueue, RunsEverythingInOrderWithOneWorker) {
  std::mutex m;
  std::vector<int> order;
  WorkQueue<Item> q(1, 100, [&](const std::shared_ptr<Item>& it) {
    std::lock_guard lock(m);
    order.push_back(it->id);
  });
  for (int i = 0; i < 50; ++i)
    ASSERT_EQ(q.push(std::make_shared<Item>(Item{i})), WorkQueue<Item>::Push::kAccepted);
  ASSERT_TRUE(q.wait_idle(std::chrono::steady_clock::now() + 5s));
  ASSERT_EQ(order.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(order[i], i);
}

TEST(WorkQueue, FullWhenCapacityWaitAndRemoveFreesASlot) {
  Gate gate;
  WorkQueue<Item> q(2, 3, [&](const std::shared_ptr<Item>&) { gate.wait(); });
  std::vector<std::shared_ptr<Item>> items;
  for (int i = 0; i < 6; ++i) items.push_back(std::make_shared<Item>(Item{i}));
  EXPECT_EQ(q.push(items[0]), WorkQueue<Item>::Push::kAccepted);
  EXPECT_EQ(q.push(items[1]), WorkQueue<Item>::Push::kAccepted);
  ASSERT_TRUE(gate.wait_for_waiters(2));  // both workers busy: the next three wait
  EXPECT_EQ(q.running(), 2u);
  for (int i = 2; i < 5; ++i) EXPECT_EQ(q.push(items[i]), WorkQueue<Item>::Push::kAccepted);
  EXPECT_EQ(q.depth(), 3u);
  EXPECT_EQ(q.push(items[5]), WorkQueue<Item>::Push::kFull);
  EXPECT_TRUE(q.remove(items[3].get()));
  EXPECT_FALSE(q.remove(items[3].get()));
  EXPECT_FALSE(q.remove(items[0].get())) << "a running item cannot be removed";
  EXPECT_EQ(q.push(items[5]), WorkQueue<Item>::Push::kAccepted);
  EXPECT_FALSE(q.wait_idle(std::chrono::steady_clock::now() + 50ms));
  gate.open();
  EXPECT_TRUE(q.wait_idle(std::chrono::steady_clock::now() + 5s));
}

TEST(WorkQueue, CloseRefusesNewItemsButFinishesQueuedOnes) {
  std::atomic<int> ran{0};
  Gate gate;
  WorkQueue<Item> q(1, 10, [&](const std::shared_ptr<Item>&) {
    gate.wait();
    ++ran;
  });
  for (int i = 0; i < 3; ++i) q.push(std::make_shared<Item>(Item{i}));
  q.close();
  EXPECT_EQ(q.push(std::make_shared<Item>(Item{9})), WorkQueue<Item>::Push::kClosed);
  gate.open();
  EXPECT_TRUE(q.wait_idle(std::chrono::steady_clock::now() + 5s));
  EXPECT_EQ(ran, 3);
}

TEST(WorkQueue, StopReturnsWhatNeverRanAndJoins) {
  Gate gate;
  WorkQueue<Item> q(1, 10, [&](const std::shared_ptr<Item>&) { gate.wait(); });
  for (int i = 0; i < 4; ++i) q.push(std::make_shared<Item>(Item{i}));
  ASSERT_TRUE(gate.wait_for_waiters(1));
  std::thread opener([&] {
    std::this_thread::sleep_for(50ms);
    gate.open();
  });
  const auto left = q.stop();
  opener.join();
  ASSERT_EQ(left.size(), 3u);
  EXPECT_EQ(left[0]->id, 1);
  EXPECT_EQ(q.push(std::make_shared<Item>(Item{7})), WorkQueue<Item>::Push::kClosed);
}

TEST(WorkQueue, AThrowingStageDoesNotKillTheWorker) {
  std::atomic<int> ran{0};
  WorkQueue<Item> q(1, 10, [&](const std::shared_ptr<Item>& it) {
    ++ran;
    if (it->id % 2 == 0) throw std::runtime_error("stage failed");
  });
  for (int i = 0; i < 6; ++i) q.push(std::make_shared<Item>(Item{i}));
  EXPECT_TRUE(q.wait_idle(std::chrono::steady_clock::now() + 5s));
  EXPECT_EQ(ran, 6);
}

}  // namespace
}  // namespace nonobtuse::server
