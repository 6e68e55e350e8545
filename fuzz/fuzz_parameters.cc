// libFuzzer harness: a scene file against every declared parameter, as
// lamella reads it: Parameters::parse, overrides, the origin of an entry
// (which walks the file's text), the check for entries that would not act
// (another walk), named constants and an expression. Lines
// at the start of the input of the form '-s Section/Entry=value' become
// overrides. Every malformed scene must end in InputError.

#include <deal.II/base/parameter_handler.h>

#include <lamella/app/input_checks.h>
#include <lamella/app/simulation.h>
#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>

#include "fuzz_support.h"

#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  std::string              text(reinterpret_cast<const char *>(data), size);
  std::vector<std::string> overrides;
  while (text.rfind("-s ", 0) == 0)
    {
      const auto end = text.find('\n');
      overrides.push_back(text.substr(3, end == std::string::npos ? std::string::npos : end - 3));
      text = end == std::string::npos ? "" : text.substr(end + 1);
    }
  const std::string file = lamella::fuzzing::scratch_file(
    reinterpret_cast<const std::uint8_t *>(text.data()), text.size(), "prm", ".prm");
  dealii::ParameterHandler handler;
  lamella::Simulation::declare_parameters(handler);
  lamella::Parameters prm(handler);
  try
    {
      prm.parse(file, overrides);
      std::vector<std::string> stages;
      {
        lamella::Subsection s(prm, "Simulation");
        stages = prm.get_list("Stages");
      }
      // The walk over the scene's text for entries that would not act.
      lamella::require_consistent_scene(prm, stages, lamella::Simulation::declare_parameters);
      lamella::Subsection s(prm, "Initial conditions");
      prm.origin("Thickness");
      const auto constants = lamella::parse_constants(prm, "Function constants");
      lamella::parse_expression(prm, "Thickness", constants);
    }
  catch (const lamella::InputError &)
    {}
  return 0;
}
