#pragma once

#include <deal.II/base/function.h>

#include <lamella/mesh/junction_graph.h>
#include <lamella/physics/film_state.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace lamella
{
  /// What a run reports about itself every few steps (diagnostics.csv).
  struct DiagnosticsRow
  {
    unsigned int step = 0;
    double       time = 0;
    double       mass = 0;        ///< rho int h dA over all films [kg]
    double       mass_drift = 0;  ///< max over components |m - m0| / m0
    double       min_thickness_nm = 0, max_thickness_nm = 0;
    double       wave_energy = 0; ///< 1/2 (h'^T M h' + c^2 h^T K h) [m^4/s^2]
    double       max_speed = 0;    ///< max |u| over triangles [m/s]
    double       l2_error_nm = -1; ///< RMS of h - h_exact over the surface; -1: none
    /// Of the step's linear solves (FilmState::StepReport): most CG
    /// iterations, largest final residual relative to the initial one, and
    /// the largest relative mass correction a scheme applied.
    unsigned int solver_iterations = 0;
    double       solver_residual   = 0;
    double       mass_fixup        = 0;
    /// Moving surfaces: max over bubbles |V - V_target| / V_target of the
    /// air volume (0 without bubbles or motion), and the largest normal
    /// (Lagrangian) vertex speed [m/s].
    double       volume_drift      = 0;
    double       max_normal_speed  = 0;
    /// Remeshing: edits and T1 events since the run started (StepReport), and Plateau's
    /// laws counted on a foam: border edges without three films, junction
    /// points without four borders (0 where the laws hold).
    unsigned int remesh_edits = 0, t1_events = 0;
    unsigned int borders_not_three = 0, junctions_not_four = 0;
    /// Vertices whose step the clearance to another film cut short, in this step.
    unsigned int clearance_limited = 0;
    /// Vertices held where their move would squeeze a sliver, in this step.
    unsigned int slivers_held = 0;
  };

  /// Film mass per connected component (the quantity the physics must
  /// conserve), thickness range, wave energy and the error against an
  /// analytic solution.
  class Diagnostics
  {
  public:
    explicit Diagnostics(const FilmState &initial);
    /// For a resumed run: drift stays relative to the original start's
    /// masses @p initial_masses (one per component), not the checkpoint's.
    Diagnostics(const FilmState &state, std::vector<double> initial_masses);

    /// @p exact: analytic thickness [m] at the state's time, or nullptr.
    DiagnosticsRow measure(const FilmState &state, dealii::Function<3> *exact) const;

    unsigned int n_components() const { return initial_mass.size(); }
    /// After a change of the mesh (state.topology_version): each vertex
    /// takes the component of the vertex it came from (state.vertex_origin).
    void follow(const FilmState &state);
    /// The components numbered afresh from the mesh (a step undone back
    /// onto the mesh before a remesh).
    void follow_fresh(const FilmState &state);
    const std::vector<double> &initial_masses() const { return initial_mass; }

    /// Starts diagnostics.csv with its header. Rows are flushed as they are
    /// made: a killed run keeps every row. Failures throw OutputError.
    void open_csv(const std::string &file_name);
    /// Continues a file a checkpoint saw @p bytes long: cuts the rows a
    /// killed run wrote after the checkpoint and appends. Returns false (and
    /// starts a new file) when the file is missing or shorter.
    bool continue_csv(const std::string &file_name, std::uint64_t bytes);
    /// Length of the file so far and the FNV-1a of its bytes (what a
    /// checkpoint records, so that a resume can tell the run's own file).
    std::uint64_t csv_bytes() const { return bytes_written; }
    std::uint64_t csv_digest() const { return digest; }
    /// FNV-1a of the first @p bytes of @p file_name; false if the file is
    /// missing or shorter.
    static bool prefix_digest(const std::string &file_name, std::uint64_t bytes,
                              std::uint64_t &digest);
    void append(const DiagnosticsRow &row);

  private:
    std::vector<unsigned int> vertex_component;
    std::vector<double>       initial_mass;
    /// Plateau's laws counted on the mesh of one topology_version: they
    /// change only with the connectivity, not as the vertices move.
    mutable unsigned int  counted_topology = ~0u;
    mutable PlateauCounts plateau;
    std::ofstream             csv;
    std::string               csv_name;
    std::uint64_t             bytes_written = 0;
    std::uint64_t             digest = 0;
  };
} // namespace lamella
