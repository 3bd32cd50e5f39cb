// SPDX-License-Identifier: GPL-2.0-or-later
#include "servo/worker.h"

#include <stdexcept>
#include <utility>

namespace asv {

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
  }
  changed_.notify_all();
}

void Worker::wait() {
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
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stop_ || (running_ && task_); });
    if (stop_) return;
    std::function<void()> task = std::move(task_);
    task_ = nullptr;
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
    changed_.notify_all();
  }
}

}  // namespace asv
