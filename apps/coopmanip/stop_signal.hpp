#pragma once

// Ctrl-C and SIGTERM while a run goes: they ask it to stop (it then writes what it computed) rather than kill
// it. One per command, for as long as it runs; the handlers in force before come back afterwards.

#include <atomic>
#include <csignal>

namespace coopmanip::app {

class StopOnSignal {
 public:
  StopOnSignal() {
    flag() = false;
    previous_int_ = std::signal(SIGINT, &StopOnSignal::handle);
    previous_term_ = std::signal(SIGTERM, &StopOnSignal::handle);
  }
  ~StopOnSignal() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  /// True once a signal came (or stop() was called).
  bool requested() const { return flag().load(); }
  void stop() { flag() = true; }
  /// The flag itself, for what polls it while it works (a study's cases).
  const std::atomic<bool>* flagPointer() const { return &flag(); }

 private:
  static std::atomic<bool>& flag() {
    static std::atomic<bool> f{false};
    return f;
  }
  static void handle(int) { flag() = true; }

  using Handler = void (*)(int);
  Handler previous_int_, previous_term_;
};

}  // namespace coopmanip::app
