#include <lamella/base/errors.h>
#include <lamella/physics/stage.h>

#include <sstream>

namespace lamella
{
  void require_stable_step(double dt, double limit, const std::string &method,
                           const std::string &remedy)
  {
    if (!(dt > limit))
      return;
    std::ostringstream msg;
    msg << "Simulation/Time step = " << dt << " s exceeds the stability limit " << limit
        << " s of " << method << " on this mesh; " << remedy;
    throw UnstableTimeStep(msg.str());
  }

  std::string stability_note(double dt, double limit, const std::string &method)
  {
    if (!(dt > 0.9 * limit))
      return "";
    std::ostringstream msg;
    msg << "dt = " << dt << " s is at or above the stability limit ~" << limit << " s of "
        << method;
    return msg.str();
  }
} // namespace lamella
