#pragma once

#include <string>

namespace lamella
{
  /// SIGINT (Ctrl-C) and SIGTERM (kill, timeout, a batch system) ask the
  /// run to stop after the current step instead of killing it mid-write.
  /// While an Interruption exists the two signals only set a flag, which the
  /// time loop reads between steps; a second signal of either kind ends the
  /// process at once (the default action comes back after the first).
  class Interruption
  {
  public:
    Interruption();
    ~Interruption();
    Interruption(const Interruption &) = delete;
    Interruption &operator=(const Interruption &) = delete;

    /// The signal that asked to stop, or 0.
    int requested() const;

    /// "SIGINT", "SIGTERM".
    static std::string name(int signal_number);
  };
} // namespace lamella
