#include "remesh/stage.h"

#include <utility>

namespace nonobtuse {

StopToken::StopToken(ProgressFn progress, double time_budget_s)
    : progress_(std::move(progress)), budget_s_(time_budget_s), has_deadline_(time_budget_s > 0) {
  if (has_deadline_) {
    deadline_ = start_ + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(time_budget_s));
  }
}

void StopToken::checkpoint(double fraction, std::string_view stage) const {
  if (progress_ && !progress_(from_ + (to_ - from_) * fraction, stage)) throw Cancelled();
}

double StopToken::elapsed_s() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

StopToken StopToken::part(double from, double to) const {
  StopToken t = *this;
  t.from_ = from_ + (to_ - from_) * from;
  t.to_ = from_ + (to_ - from_) * to;
  return t;
}

}  // namespace nonobtuse
