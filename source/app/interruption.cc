#include <lamella/app/interruption.h>

#include <csignal>

namespace lamella
{
  namespace
  {
    volatile std::sig_atomic_t pending = 0;

    extern "C" void note_signal(int signal_number)
    {
      pending = signal_number;
    }

    struct sigaction previous_int, previous_term;
  } // namespace

  Interruption::Interruption()
  {
    pending = 0;
    struct sigaction action = {};
    action.sa_handler       = note_signal;
    sigemptyset(&action.sa_mask);
    // SA_RESETHAND: the first signal is noted, the second one kills.
    // SA_RESTART: a write interrupted by the signal carries on.
    action.sa_flags = SA_RESETHAND | SA_RESTART;
    sigaction(SIGINT, &action, &previous_int);
    sigaction(SIGTERM, &action, &previous_term);
  }

  Interruption::~Interruption()
  {
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
  }

  int Interruption::requested() const
  {
    return pending;
  }

  std::string Interruption::name(int signal_number)
  {
    return signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM" : "signal " + std::to_string(signal_number);
  }
} // namespace lamella
