#include <deal.II/base/function_parser.h>
#include <deal.II/base/utilities.h>
#include <deal.II/lac/vector.h>

#include <lamella/app/input_checks.h>
#include <lamella/base/errors.h>
#include <lamella/base/registry.h>
#include <lamella/mesh/mesh_source.h>
#include <lamella/physics/film_flow.h>
#include <lamella/physics/stage.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>

namespace lamella
{
  void require_finite_expressions(const Parameters &prm, const SurfaceMesh &mesh, double t)
  {
    for (const auto &e : prm.expressions())
      {
        dealii::FunctionParser<3> f(e.n_components);
        f.initialize("x,y,z,t", e.text, e.constants, /*time_dependent=*/true);
        f.set_time(t);
        const bool per_vertex = e.n_components == 1;
        const unsigned int n  = per_vertex ? mesh.n_vertices() : mesh.n_triangles();
        dealii::Vector<double> value(e.n_components);
        for (unsigned int k = 0; k < n; ++k)
          {
            dealii::Point<3> p;
            if (per_vertex)
              p = mesh.vertices[k];
            else
              {
                for (const unsigned int v : mesh.triangles[k])
                  p += mesh.vertices[v];
                p /= 3.;
              }
            f.vector_value(p, value);
            for (unsigned int c = 0; c < e.n_components; ++c)
              if (!std::isfinite(value[c]))
                {
                  std::ostringstream msg;
                  msg << e.origin << ": not finite (" << value[c] << ")"
                      << (e.n_components > 1 ? " in component " + std::to_string(c + 1) : "")
                      << " at " << (per_vertex ? "vertex " : "the centroid of triangle ") << k
                      << ", (" << p[0] << ", " << p[1] << ", " << p[2] << "), t = " << t << " s";
                  throw InputError(msg.str());
                }
          }
      }
  }

  namespace
  {
    std::string without_spaces(std::string s)
    {
      s.erase(std::remove_if(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c); }),
              s.end());
      return s;
    }

    std::vector<std::string> split_path(const std::string &path)
    {
      return dealii::Utilities::split_string_list(path, '/');
    }

    /// The top-level subsections that @p declare creates.
    std::vector<std::string> subsections_of(const std::function<void(dealii::ParameterHandler &)> &declare)
    {
      dealii::ParameterHandler scratch;
      declare(scratch);
      std::ostringstream text;
      scratch.print_parameters(text, dealii::ParameterHandler::ShortPRM);
      std::istringstream       in(text.str());
      std::vector<std::string> out;
      std::string              line;
      while (std::getline(in, line))
        if (line.rfind("subsection ", 0) == 0)
          out.push_back(collapse_whitespace(line.substr(11)));
      return out;
    }

    /// "Section/Sub/Entry" of every entry the scene file or a -s sets, and
    /// whether a -s set it.
    std::map<std::string, bool> entries_set(const Parameters &prm)
    {
      std::map<std::string, bool> out;
      std::istringstream       in(prm.file_text());
      std::vector<std::string> open;
      std::string              line;
      const auto               joined = [&](const std::string &entry) {
        std::string path;
        for (const auto &s : open)
          path += s + "/";
        return path + entry;
      };
      while (std::getline(in, line))
        {
          // Continuation lines, as ParameterHandler joins them.
          for (std::string more; !line.empty() && line.back() == '\\' && std::getline(in, more);)
            line = line.substr(0, line.size() - 1) + more;
          line = dealii::Utilities::trim(line.substr(0, line.find('#')));
          if (line.rfind("subsection ", 0) == 0)
            open.push_back(collapse_whitespace(line.substr(11)));
          else if (line == "end" && !open.empty())
            open.pop_back();
          else if (line.rfind("set ", 0) == 0 && line.find('=') != std::string::npos)
            out[joined(collapse_whitespace(line.substr(4, line.find('=') - 4)))] = false;
        }
      for (const auto &o : prm.override_list())
        {
          std::vector<std::string> path = split_path(o.substr(0, o.find('=')));
          std::string              p;
          for (const auto &s : path)
            p += (p.empty() ? "" : "/") + s;
          out[p] = true;
        }
      return out;
    }

    /// The value of the entry at @p path; throws InputError if there is
    /// none (a line this walk reads differently from ParameterHandler).
    std::string value_at(dealii::ParameterHandler &handler, const std::vector<std::string> &path)
    {
      unsigned int entered = 0;
      try
        {
          for (; entered + 1 < path.size(); ++entered)
            handler.enter_subsection(path[entered]);
          const std::string value = handler.get(path.back());
          for (; entered > 0; --entered)
            handler.leave_subsection();
          return value;
        }
      catch (const dealii::ExceptionBase &)
        {
          for (; entered > 0; --entered)
            handler.leave_subsection();
          throw InputError("no entry");
        }
    }

    /// Throws "FILE:LINE: Section/Entry = 'value': PROBLEM" for @p path.
    [[noreturn]] void refuse(Parameters &prm, const std::vector<std::string> &path,
                             const std::string &problem)
    {
      std::vector<std::unique_ptr<Subsection>> inside;
      for (unsigned int k = 0; k + 1 < path.size(); ++k)
        inside.push_back(std::make_unique<Subsection>(prm, path[k]));
      prm.fail(path.back(), problem);
    }

    /// Where the entry at @p path was set (Parameters::origin).
    std::string origin_at(Parameters &prm, const std::vector<std::string> &path)
    {
      std::vector<std::unique_ptr<Subsection>> inside;
      for (unsigned int k = 0; k + 1 < path.size(); ++k)
        inside.push_back(std::make_unique<Subsection>(prm, path[k]));
      return prm.origin(path.back());
    }

    std::string listed(const std::vector<std::string> &stages)
    {
      std::string out;
      for (const auto &s : stages)
        out += (out.empty() ? "" : ", ") + s;
      return out;
    }
  } // namespace

  void require_consistent_scene(Parameters &prm, const std::vector<std::string> &stages,
                                const std::function<void(dealii::ParameterHandler &)> &declare)
  {
    const auto has = [&](const std::string &stage) {
      return std::find(stages.begin(), stages.end(), stage) != stages.end();
    };
    {
      Subsection s(prm, "Simulation");
      for (unsigned int k = 0; k < stages.size(); ++k)
        if (std::count(stages.begin(), stages.begin() + k, stages[k]))
          prm.fail("Stages", "stage '" + stages[k] + "' is listed twice: it would run twice per step");
      // What 'film flow' does already (eqs. 26, 28): its scheme propagates
      // the thickness waves and its flux transports the thickness.
      for (const char *twice : {"thickness waves", "transport"})
        if (has("film flow") && has(twice))
          prm.fail("Stages", std::string("'film flow' and '") + twice + "' together would " +
                               (std::string(twice) == "transport" ? "transport the thickness"
                                                                  : "propagate thickness waves") +
                               " twice per step ('film flow' includes it): list one of them");
    }

    // An entry a selected stage reads may still act only with some of its
    // stage's settings: Normal motion/Solver only for the semi-implicit
    // integrator.
    struct Setting
    {
      std::string              entry;  ///< "Normal motion/Integrator"
      std::vector<std::string> values; ///< it acts with one of these
      bool                     unless = false; ///< or: with none of these
    };
    struct Owner
    {
      std::string              family, selector; ///< "stage", "Simulation/Stages"
      std::vector<std::string> names;            ///< any of these selected makes it act
      std::vector<Setting>     needs = {};       ///< and all of these hold
      std::string              note  = {};       ///< appended to the refusal
    };
    // Who reads each subsection: the selectable modules' own ones, and the
    // shared ones only some stages read.
    std::map<std::string, Owner> owner;
    for (const auto &e : Registry<FlowScheme>::entries())
      for (const auto &s : subsections_of(e.declare_parameters))
        owner[s] = {"flow scheme", "Film flow/Scheme", {e.name}};
    for (const auto &e : Registry<Stage>::entries())
      for (const auto &s : subsections_of(e.declare_parameters))
        owner.emplace(s, Owner{"stage", "Simulation/Stages", {e.name}});
    for (const auto &e : Registry<MeshSource>::entries())
      for (const auto &s : subsections_of(e.declare_parameters))
        owner["Mesh/" + s] = {"mesh source", "Mesh/Source", {e.name}};
    owner["Advection"]                  = {"stage", "Simulation/Stages", {"film flow", "transport"}};
    owner["Physics/Surface tension"]    = {"stage", "Simulation/Stages", {"normal motion"}};
    owner["Physics/Gravity"]            = {"stage", "Simulation/Stages", {"film flow", "normal motion"}};
    owner["Initial conditions/Velocity"] = {"stage", "Simulation/Stages", {"film flow"}};
    // The shared linear solver: the normal motion takes only its tolerance
    // and iteration cap (its matrix changes every step: its own Solver).
    owner["Linear solver"]        = {"stage", "Simulation/Stages", {"film flow", "thickness waves", "normal motion"}};
    owner["Linear solver/Method"] = {"stage", "Simulation/Stages", {"film flow", "thickness waves"}, {},
                                     "; the normal motion's solver is Normal motion/Solver"};
    const std::vector<Setting> semi_implicit = {{"Normal motion/Integrator", {"semi-implicit"}}};
    owner["Normal motion/Solver"] = {"stage", "Simulation/Stages", {"normal motion"}, semi_implicit};
    owner["Normal motion/Preconditioner reuse"] = {
      "stage", "Simulation/Stages", {"normal motion"}, {semi_implicit[0], {"Normal motion/Solver", {"amg"}}}};
    owner["Normal motion/Volume change time"] = {
      "stage", "Simulation/Stages", {"normal motion"}, {{"Normal motion/Bubble volumes", {""}, true}}};

    dealii::ParameterHandler defaults;
    declare(defaults);
    const auto selected = [&](const Owner &o) -> std::vector<std::string> {
      if (o.family == "stage")
        return stages;
      if (o.family == "flow scheme")
        return has("film flow") ? std::vector<std::string>{value_at(prm.handler(), split_path(o.selector))}
                                : std::vector<std::string>{};
      return {value_at(prm.handler(), split_path(o.selector))};
    };
    const auto given = entries_set(prm);
    for (const auto &[entry, by_override] : given)
      {
        const auto path = split_path(entry);
        try
          {
            if (path.size() < 2 ||
                without_spaces(value_at(prm.handler(), path)) == without_spaces(value_at(defaults, path)))
              continue;
          }
        catch (const InputError &)
          {
            continue; // not an entry after all: nothing to check
          }
        // The most specific owner: "Physics/Gravity" before "Physics",
        // "Mesh/Icosphere" before "Mesh".
        const Owner *o = nullptr;
        for (unsigned int k = 0; k < path.size() && !o; ++k)
          {
            std::string p;
            for (unsigned int j = 0; j < path.size() - k; ++j)
              p += (j ? "/" : "") + path[j];
            if (const auto it = owner.find(p); it != owner.end())
              o = &it->second;
          }
        // A -s that switches the module (-s 'Mesh/Source=rectangle' on a
        // scene made for a mesh file) leaves the file's settings for the
        // other modules alone; an entry given by -s itself must act.
        if (!o || (!by_override && given.count(o->selector) && given.at(o->selector)))
          continue;
        const auto chosen = selected(*o);
        bool       acts   = false;
        for (const auto &name : o->names)
          acts = acts || std::find(chosen.begin(), chosen.end(), name) != chosen.end();
        if (acts)
          {
            for (const auto &need : o->needs)
              {
                // As for modules: a -s that changes the setting leaves
                // the file's entries that depend on it alone.
                if (!by_override && given.count(need.entry) && given.at(need.entry))
                  continue;
                const auto  at    = split_path(need.entry);
                const auto  value = without_spaces(value_at(prm.handler(), at));
                bool        found = false;
                std::string choices;
                for (const auto &v : need.values)
                  {
                    found = found || value == without_spaces(v);
                    choices += (choices.empty() ? "'" : " or '") + v + "'";
                  }
                if (found != need.unless)
                  continue;
                const bool given_at_all = need.unless && need.values == std::vector<std::string>{""};
                refuse(prm, path,
                       "read only when " + need.entry +
                         (given_at_all ? " is given, and it is empty"
                                       : (need.unless ? " is not " : " is ") + choices + ", and it is '" +
                                           value_at(prm.handler(), at) + "'") +
                         " (" + origin_at(prm, at) + "): it would have no effect" + o->note);
              }
            continue;
          }
        std::string readers;
        for (const auto &name : o->names)
          readers += (readers.empty() ? "'" : " or '") + name + "'";
        refuse(prm, path,
               "only " + o->family + " " + readers + " reads this entry, and " + o->selector +
                 (o->family == "stage" ? " does not list it (" + listed(stages) + ")"
                  : chosen.empty()      ? " does not apply (no 'film flow' stage)"
                                        : " is '" + chosen.front() + "'") +
                 ": it would have no effect" + o->note);
      }
  }
} // namespace lamella
