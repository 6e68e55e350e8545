#pragma once

#include <chrono>
#include <string>

namespace lamella
{
  /// One self-rewriting progress line with ETA when stdout is a terminal;
  /// silent otherwise (logs stay clean).
  class ProgressLine
  {
  public:
    /// @p first_step: where a resumed run starts (the rate and ETA count
    /// only the steps of this session).
    ProgressLine(unsigned int total_steps, bool enabled, unsigned int first_step = 0);
    void update(unsigned int step, double time);
    void finish();

  private:
    using Clock = std::chrono::steady_clock;
    unsigned int      total, first;
    bool              enabled;
    Clock::time_point start, last;
    bool              printed = false;
  };
} // namespace lamella
