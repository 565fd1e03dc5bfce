// What every remeshing stage shares: the caller's progress and cancellation
// hook, one stop token that carries it together with the time budget, and the
// angle bound. Methods include this, not the dispatcher (remesh/remesh.h).
#pragma once

#include "quality/angle_bounds.h"

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string_view>

namespace nonobtuse {

// Progress and cancellation hook: called between passes with the fraction done
// (0..1) and the current stage; returning false cancels.
using ProgressFn = std::function<bool(double fraction, std::string_view stage)>;

// Thrown when the caller cancels: the stage's work is abandoned.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// How a stage is stopped. Two ways, with two outcomes:
// - the caller cancels through its progress hook: checkpoint() throws
//   Cancelled and the result is lost;
// - the time budget runs out: expired() turns true and the stage stops short
//   at the next safe point, returning a valid result and saying so.
// A default token never stops. Copies share the deadline; part() gives a
// sub-stage its own slice of the progress scale. Owns no thread and keeps no
// global state, so concurrent jobs each pass their own.
class StopToken {
 public:
  using Clock = std::chrono::steady_clock;

  StopToken() = default;
  // The budget (seconds, >= 0; 0 = none) counts from now.
  explicit StopToken(ProgressFn progress, double time_budget_s = 0);

  // Between passes: reports `fraction` (0..1) of this stage as `stage`;
  // throws Cancelled when the hook returns false. Without a hook, nothing.
  void checkpoint(double fraction, std::string_view stage) const;
  // Inside a pass, cheap enough to poll every few hundred elements: whether
  // the time budget is spent. Always false without a budget.
  bool expired() const { return has_deadline_ && Clock::now() >= deadline_; }

  double time_budget_s() const { return budget_s_; }  // 0 = none
  double elapsed_s() const;                           // since the token was made
  bool has_progress() const { return static_cast<bool>(progress_); }

  // The same hook and deadline, with this part's progress 0..1 mapped to
  // [from, to] of this token's scale.
  StopToken part(double from, double to) const;

 private:
  ProgressFn progress_;
  double from_ = 0, to_ = 1;  // where this token's 0..1 lies on the hook's scale
  double budget_s_ = 0;
  bool has_deadline_ = false;
  Clock::time_point start_ = Clock::now();
  Clock::time_point deadline_{};
};

}  // namespace nonobtuse
