// SPDX-License-Identifier: GPL-2.0-or-later
#include "sim/worker.h"

#include <chrono>
#include <stdexcept>
#include <utility>

namespace asv {

namespace {
/// How long a thread that waits (the worker for its next task, the caller for the task's end)
/// polls before it sleeps on the condition variable. Woken from sleep, a thread of this virtual
/// machine started 0.1-3 ms late, a third of a
/// step; polling, it starts within microseconds. It yields as it polls: another runnable thread
/// on its core still runs.
constexpr std::chrono::microseconds kPoll{2000};

template <class Ready>
void poll(const Ready& ready) {
  const auto until = std::chrono::steady_clock::now() + kPoll;
  while (!ready() && std::chrono::steady_clock::now() < until) std::this_thread::yield();
}
}  // namespace

Worker::Worker() : thread_([this] { loop(); }) {}

Worker::~Worker() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !running_; });
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void Worker::start(std::function<void()> task) {
  if (!task) throw std::logic_error("Worker::start: empty task");
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (running_) throw std::logic_error("Worker::start: the previous task has not been waited for");
    task_ = std::move(task);
    error_ = nullptr;
    running_ = true;
    pending_ = true;
  }
  changed_.notify_all();
}

void Worker::wait() {
  poll([this] { return !running_; });
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !running_; });
    std::swap(error, error_);
  }
  if (error) std::rethrow_exception(error);
}

void Worker::alongside(std::function<void()> there, const std::function<void()>& here) {
  const bool started = static_cast<bool>(there);
  if (started) start(std::move(there));
  std::exception_ptr failed;
  try {
    here();
  } catch (...) {
    failed = std::current_exception();
  }
  if (started) {
    try {
      wait();
    } catch (...) {
      if (!failed) failed = std::current_exception();
    }
  }
  if (failed) std::rethrow_exception(failed);
}

void Worker::loop() {
  for (;;) {
    poll([this] { return pending_ || stop_; });
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return stop_ || pending_; });
    if (stop_) return;
    std::function<void()> task = std::move(task_);
    task_ = nullptr;
    pending_ = false;
    lock.unlock();
    std::exception_ptr error;
    try {
      task();
    } catch (...) {
      error = std::current_exception();
    }
    task = nullptr;  // the task's captures die before wait() returns
    lock.lock();
    error_ = error;
    running_ = false;
    lock.unlock();
    changed_.notify_all();
  }
}

}  // namespace asv
