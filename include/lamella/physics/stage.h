#pragma once

#include <deal.II/base/parameter_handler.h>

#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>
#include <lamella/base/registry.h>
#include <lamella/physics/film_state.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace lamella
{
  /// One stage of the time step (ARCHITECTURE.md: body forces, advection,
  /// thickness/flow scheme, evaporation, ...). A scene lists the stages it
  /// needs by name; an unlisted stage is never built and costs nothing.
  class Stage
  {
  public:
    virtual ~Stage() = default;
    virtual void parse_parameters(Parameters &prm) = 0;
    /// Once per mesh and time step size: factor, precompute, check limits.
    virtual void initialize(FilmState &state, double dt) = 0;
    virtual void advance(FilmState &state, double dt) = 0;
    /// A sentence that helps explain a blow-up in @p state (the last valid
    /// one): a stability limit, a Courant or Mach number.
    virtual std::string diagnose(const FilmState & /*state*/, double /*dt*/) const { return ""; }
    /// Wall seconds spent in the stage's parts so far (for the per-stage
    /// breakdown in summary.json); empty if it has none.
    virtual std::map<std::string, double> part_timings() const { return {}; }
    /// What the stage carries from one step to the next beyond FilmState
    /// (a reference volume, a history), for checkpoints; restored after
    /// initialize() when a run resumes. Empty: nothing.
    virtual std::vector<double> carried_state() const { return {}; }
    virtual void                restore_carried_state(const std::vector<double> & /*state*/) {}
  };

  /// Splits a stage's step into named parts: lap(part) adds the wall time
  /// since the previous lap (or construction) to seconds[part].
  class PartClock
  {
  public:
    explicit PartClock(std::map<std::string, double> &seconds)
      : seconds(seconds), start(std::chrono::steady_clock::now())
    {}
    void lap(const std::string &part)
    {
      const auto now = std::chrono::steady_clock::now();
      seconds[part] += std::chrono::duration<double>(now - start).count();
      start = now;
    }

  private:
    std::map<std::string, double>        &seconds;
    std::chrono::steady_clock::time_point start;
  };

  /// A time step above an explicit method's stability limit, found at
  /// start-up: the application puts Simulation/Time step's file:line in
  /// front (other InputErrors of Stage::initialize name their own entry).
  class UnstableTimeStep : public InputError
  {
  public:
    using InputError::InputError;
  };

  /// Start-up check of an explicit method: throws UnstableTimeStep naming
  /// the time step when dt exceeds @p limit, suggesting @p remedy.
  void require_stable_step(double dt, double limit, const std::string &method,
                           const std::string &remedy);

  /// For Stage::diagnose(): a sentence when dt is at or near @p limit.
  std::string stability_note(double dt, double limit, const std::string &method);
} // namespace lamella
