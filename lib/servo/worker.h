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
  bool running_ = false;  ///< a task was started and has not returned yet
  bool stop_ = false;
  // The same states, read without the mutex while polling (worker.cpp, kPoll): a task waits to be
  // taken; a task was started and has not returned; the destructor has set stop_.
  std::atomic<bool> pending_{false}, busy_{false}, stopping_{false};
  std::exception_ptr error_;
  std::thread thread_;  ///< last: starts after every member it reads
};

}  // namespace asv
