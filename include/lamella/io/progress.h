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
    ProgressLine(unsigned int total_steps, bool enabled);
    void update(unsigned int step, double time);
    void finish();

  private:
    using Clock = std::chrono::steady_clock;
    unsigned int      total;
    bool              enabled;
    Clock::time_point start, last;
    bool              printed = false;
  };
} // namespace lamella
