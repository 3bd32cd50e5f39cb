// SPDX-License-Identifier: GPL-2.0-or-later
// One persistent thread that runs one task at a time: the second core of the two-camera capture.
// A thread made per frame (std::async) costs its creation every frame and makes a node's thread
// count come and go; this one lives as long as its owner.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace asv {

class Worker {
 public:
  Worker();
  ~Worker();  ///< waits for a running task, then ends the thread
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  /// Starts `task` on the worker's thread. Throws std::logic_error if a task is still running
  /// (wait() for it first) or `task` is empty.
  void start(std::function<void()> task);
  /// Blocks until the started task has returned; rethrows what it threw. Returns at once when no
  /// task was started.
  void wait();
  /// Runs `there` on the worker's thread (none when empty) and `here` on the calling one, and
  /// returns once both have: what `here` threw is rethrown first (after `there` has returned,
  /// since it may read what `here` owns), else what `there` threw.
  void alongside(std::function<void()> there, const std::function<void()>& here);

 private:
  void loop();
  std::mutex mutex_;
  std::condition_variable changed_;
  std::function<void()> task_;
  // Written under the mutex (the condition variable's predicates), and atomic so that a waiting
  // thread can poll them without it first (worker.cpp, kPoll).
  std::atomic<bool> pending_{false};  ///< a task was started and the worker has not taken it yet
  std::atomic<bool> running_{false};  ///< a task was started and has not returned yet
  std::atomic<bool> stop_{false};     ///< the destructor asks the thread to end
  std::exception_ptr error_;
  std::thread thread_;  ///< last: starts after every member it reads
};

}  // namespace asv
