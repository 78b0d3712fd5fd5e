#include "core/helper_thread.h"

#include <condition_variable>
#include <mutex>
#include <thread>

namespace tribo {

struct HelperThread::State {
  std::mutex mutex;
  std::condition_variable wake, done;
  Job job = nullptr;
  void* context = nullptr;
  bool pending = false, quit = false;
  std::thread thread;
};

HelperThread::HelperThread() : state_(new State) {
  State* s = state_;
  s->thread = std::thread([s] {
    std::unique_lock<std::mutex> lock(s->mutex);
    while (true) {
      s->wake.wait(lock, [s] { return s->pending || s->quit; });
      if (s->quit) return;
      lock.unlock();
      s->job(s->context);
      lock.lock();
      s->pending = false;
      s->done.notify_one();
    }
  });
}

HelperThread::~HelperThread() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->quit = true;
  }
  state_->wake.notify_one();
  state_->thread.join();
  delete state_;
}

void HelperThread::start(Job job, void* context) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->job = job;
    state_->context = context;
    state_->pending = true;
  }
  state_->wake.notify_one();
}

void HelperThread::wait() {
  std::unique_lock<std::mutex> lock(state_->mutex);
  state_->done.wait(lock, [this] { return !state_->pending; });
}

void run_in_two(HelperThread* helper, HelperThread::Job job, void* first, void* second) {
  if (!helper) {
    job(first);
    job(second);
    return;
  }
  helper->start(job, second);
  job(first);
  helper->wait();
}

}  // namespace tribo
