// A second thread for the field's sums, started once and reused (field.h, near_field.h).
#pragma once

#include <memory>

namespace tribo {

// Runs one job on a second thread, started once and reused: a refresh every few steps must not start a
// thread (that allocates) nor pay its start-up.
class HelperThread {
 public:
  using Job = void (*)(void* context);
  HelperThread();
  ~HelperThread();
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;
  void start(Job job, void* context);  // returns at once; the job runs on the helper
  void wait();                         // until the job started last has finished

 private:
  struct State;
  State* state_;
};

// Owns a HelperThread, if any; a copy gets a helper of its own (a thread cannot be shared), so that
// the classes holding one can keep their default copies.
class HelperHandle {
 public:
  HelperHandle() = default;
  HelperHandle(const HelperHandle& o) : thread_(o.thread_ ? std::make_unique<HelperThread>() : nullptr) {}
  HelperHandle& operator=(const HelperHandle& o) {
    if (this != &o && bool(o.thread_) != bool(thread_)) thread_ = o.thread_ ? std::make_unique<HelperThread>() : nullptr;
    return *this;
  }
  HelperHandle(HelperHandle&&) noexcept = default;
  HelperHandle& operator=(HelperHandle&&) noexcept = default;
  void start() {
    if (!thread_) thread_ = std::make_unique<HelperThread>();
  }
  HelperThread* get() const { return thread_.get(); }

 private:
  std::unique_ptr<HelperThread> thread_;
};

// Runs job(first) here and job(second) on the helper at the same time, and returns when both are done;
// without a helper (one thread), the two one after the other. Each job's result does not depend on which.
void run_in_two(HelperThread* helper, HelperThread::Job job, void* first, void* second);

}  // namespace tribo
