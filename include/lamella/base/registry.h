#pragma once

#include <deal.II/base/parameter_handler.h>

#include <lamella/base/errors.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lamella
{
  /// Modules of one family (mesh sources, stages, integrators) register here
  /// by name, ASPECT-style: a scene selects one by a string, each declares its
  /// own parameter subsection, and adding a module touches no other file.
  template <class Interface>
  class Registry
  {
  public:
    struct Entry
    {
      std::string                              name;
      std::string                              description;
      std::function<void(dealii::ParameterHandler &)> declare_parameters;
      std::function<std::unique_ptr<Interface>()>     create;
    };

    static bool add(Entry entry)
    {
      entries_().push_back(std::move(entry));
      return true;
    }

    static const std::vector<Entry> &entries() { return entries_(); }

    /// "a|b|c", for Patterns::Selection and MultipleSelection.
    static std::string names()
    {
      std::string out;
      for (const auto &e : entries())
        out += (out.empty() ? "" : "|") + e.name;
      return out;
    }

    /// One sentence per module, appended to the documentation of the entry
    /// that selects among them.
    static std::string documentation()
    {
      std::string out;
      for (const auto &e : entries())
        out += " '" + e.name + "': " + e.description;
      return out;
    }

    static void declare_all(dealii::ParameterHandler &prm)
    {
      for (const auto &e : entries())
        if (e.declare_parameters)
          e.declare_parameters(prm);
    }

    static std::unique_ptr<Interface> create(const std::string &name)
    {
      for (const auto &e : entries())
        if (e.name == name)
          return e.create();
      throw InputError("no module named '" + name + "' (known: " + names() +
                       ")");
    }

  private:
    static std::vector<Entry> &entries_()
    {
      static std::vector<Entry> list;
      return list;
    }
  };
} // namespace lamella

/// Registers CLASS (with static declare_parameters(ParameterHandler&)) in
/// the registry of INTERFACE under NAME.
#define LAMELLA_REGISTER(INTERFACE, CLASS, NAME, DESCRIPTION)                \
  namespace                                                                  \
  {                                                                          \
    const bool registered_##CLASS = ::lamella::Registry<INTERFACE>::add(     \
      {NAME,                                                                 \
       DESCRIPTION,                                                          \
       [](dealii::ParameterHandler &prm) { CLASS::declare_parameters(prm); },\
       []() -> std::unique_ptr<INTERFACE> {                                  \
         return std::make_unique<CLASS>();                                   \
       }});                                                                  \
  }
