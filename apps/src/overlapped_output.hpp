#pragma once
// Output overlapped with stepping (issue 20: "output overlapped with stepping"): a snapshot's
// fields are copied out of the run's state at its step, then written to disk by one background
// thread while the next steps run. On a GPU run the copy is the device-to-host transfer the
// synchronous write made as well; what is hidden is the HDF5 write (about 0.25 s for a 1e6
// particle 3D snapshot), which on a 2 ms step is as long as a hundred steps.
//
// One job at a time: submitting waits for the previous job first, so the writes keep their order
// and at most one snapshot's copy is held besides the state. A job's error (an output that cannot
// be written) is thrown by the next submit() or wait(), naming what failed: the run then stops
// at its next output point, not at the snapshot's own step, and the files written before stay
// complete (each snapshot is written and renamed atomically by io::SnapshotSeries).
//
// HDF5 (Debian's build is not thread-safe) is used by one thread at a time: the caller waits
// (wait()) before anything else of its own touches HDF5 (checkpoints), and the jobs are the only
// HDF5 users on the writer thread.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace geosph::app {

class OverlappedWriter {
 public:
  OverlappedWriter() : thread_([this] { loop(); }) {}
  OverlappedWriter(const OverlappedWriter&) = delete;
  OverlappedWriter& operator=(const OverlappedWriter&) = delete;
  ~OverlappedWriter() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();  // (a job in flight finishes: its file is whole or absent, never half)
  }

  /// Waits for the job before, then hands `job` to the writer thread. Returns the error of the
  /// job before ("" if none): the caller decides what an output error means.
  std::string submit(std::function<void()> job) {
    std::string error = wait();
    {
      std::lock_guard lock(m_);
      job_ = std::move(job);
    }
    cv_.notify_all();
    return error;
  }

  /// Waits until no job is in flight; returns the error of the last job ("" if none), once.
  std::string wait() {
    std::unique_lock lock(m_);
    cv_.wait(lock, [this] { return !job_; });
    std::string e;
    e.swap(error_);
    return e;
  }

 private:
  void loop() {
    std::unique_lock lock(m_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || job_; });
      if (!job_) return;  // stopping, nothing left
      auto job = job_;
      lock.unlock();
      std::string error;
      try {
        job();
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "unknown error in the output thread";
      }
      lock.lock();
      if (!error.empty() && error_.empty()) error_ = error;
      job_ = nullptr;
      cv_.notify_all();
    }
  }

  std::mutex m_;
  std::condition_variable cv_;
  std::function<void()> job_;
  std::string error_;
  bool stop_ = false;
  std::thread thread_;  // (last: started once the members above exist)
};

}  // namespace geosph::app
