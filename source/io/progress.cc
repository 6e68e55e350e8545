#include <lamella/io/progress.h>

#include <cstdio>
#include <unistd.h>

namespace lamella
{
  ProgressLine::ProgressLine(unsigned int total_steps, bool enable, unsigned int first_step)
    : total(total_steps), first(first_step), enabled(enable && ::isatty(STDOUT_FILENO)),
      start(Clock::now()), last(start)
  {}

  void ProgressLine::update(unsigned int step, double time)
  {
    if (!enabled)
      return;
    const auto now = Clock::now();
    if (step < total && now - last < std::chrono::milliseconds(200))
      return;
    last = now;
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double per_step = step > first ? elapsed / (step - first) : 0;
    const double eta = per_step * (total - step);
    std::printf("\r  step %u/%u (%3.0f%%)  t = %.4g s  %.3g ms/step  ETA %.0f s   ",
                step, total, total ? 100.0 * step / total : 100.0, time,
                1e3 * per_step, eta);
    std::fflush(stdout);
    printed = true;
  }

  void ProgressLine::finish()
  {
    if (printed)
      std::printf("\n");
    printed = false;
  }
} // namespace lamella
