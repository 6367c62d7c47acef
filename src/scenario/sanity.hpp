#pragma once
// Checks of a scenario that is well-formed but cannot be meant as written (docs/reliability.md):
//   memory   the model's memory is estimated from its counts before it is allocated, and a model
//            that does not fit the machine (or --max-memory) is refused;
//   errors   a body that starts deep inside a stem or the ground (its contact would explode);
//   warnings a diameter larger than the stem's length, two stems in the same place, a ParaView
//            interval shorter than the time step, a plan of more than 10^12 node-steps.
//
// Memory estimate: bytes = kBaseBytes + kBytesPerNode N + kBytesPerBond B + kBytesPerBody K
//                          + kBytesPerContact C + kBytesPerHistoryValue R (columns)
//                          + 8 S,
// with N nodes, B bonds, K bodies (clump spheres counted as bodies), C contact capacity (one
// slot per collider and per node when the model has contact laws: a node on the ground, a segment
// against another), R history rows, S bond sample values (doubles: (1 + 2 B) per history row, at
// most BondSamples::kValueBudget). The constants are the sizes of the arrays the model, its
// State, the step's workspace and the run's recorders hold per item, with the growth slack of
// std::vector, calibrated against the peak RSS of runs of 10^4 to 10^6 segments (sanity.cpp).
//
// Overlap of two capsules (stem axes with their radii, body spheres and cylinders): r_a + r_b - d,
// d the distance between their axes (closest points, physics/contact_geometry.hpp); "deep" is an
// overlap of more than kDeepOverlapFraction of the smaller radius.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "physics/model.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

struct ModelCounts {
  std::int64_t nodes = 0;
  std::int64_t bonds = 0;
  std::int64_t bodies = 0;            // rigid bodies, a clump's spheres each counted
  std::int64_t contact_capacity = 0;  // contact slots (0 without contact laws)
  std::int64_t history_rows = 0;      // rows of history.csv kept in memory (0: not yet known)
  std::int64_t history_columns = 0;
  std::int64_t bond_samples = 0;      // values of the bond samples (run/bond_history.hpp)
};

// Columns of history.csv, at most (run/recorders.cpp): the fixed ones, per body, per probe.
inline constexpr std::int64_t kHistoryColumnsBase = 64;
inline constexpr std::int64_t kHistoryColumnsPerBody = 16;
inline constexpr std::int64_t kHistoryColumnsPerProbe = 4;

// Values BondSamples keeps before it thins its rows (run/bond_history.hpp, which checks that
// its kValueBudget is this).
inline constexpr double kBondSampleBudget = 4194304.0;  // 2^22

// A stem's end point [m]: `end`, or `start` + `length` along `direction`.
Vec3 stem_end(const StemSpec& stem);
// The nearest whole number of `segment_length` in the stem's length (unbounded: compile()
// refuses a count beyond the bound of `segments`).
double segments_of_length(const StemSpec& stem);
// Segments of a stem as compile() will make them (segment_length: the nearest whole number, at
// least 1; capped at the bound compile() refuses beyond).
std::int64_t stem_segment_count(const StemSpec& stem);

// Counts of the model a (structure-expanded) spec compiles to, before it is built; history rows
// are left at 0 (they need the time step).
ModelCounts model_counts(const ScenarioSpec& spec);

// [bytes] estimated peak memory of a run of a model of these counts.
double estimate_memory_bytes(const ModelCounts& counts);

// [bytes] memory the machine has for a new process: MemAvailable of /proc/meminfo, else
// physical pages times the page size; nullopt when neither can be read.
std::optional<double> available_memory_bytes();

// Refuses (InputError) a model whose estimate exceeds `limit` [bytes] (the machine's available
// memory when absent), naming the estimate, the limit and the counts. `key_path`/`key`/`where`:
// what the message points at.
void check_memory(const ModelCounts& counts, std::optional<double> limit, const SourceLocation& where,
                  const std::string& key_path, std::string_view key);

// A size in bytes as an option gives it: a number with an optional suffix K, M, G or T (powers
// of 1024, case-insensitive, optionally followed by "B" or "iB"): "8G", "500M", "1.5e9".
// InputError at `option` otherwise.
double parse_memory_size(std::string_view text, std::string_view option);

// A body whose overlap with a stem or the ground (a plane) it can touch is deep: InputError
// naming both.
inline constexpr double kDeepOverlapFraction = 0.5;
void check_body_placement(const ScenarioSpec& spec, const Model& model);

// Geometry that is most likely a typing error: a diameter larger than the stem's length (stems of
// more than one segment: one segment is a lone bond, a test specimen of any proportions), two
// stems overlapping deeply.
std::vector<std::string> geometry_warnings(const ScenarioSpec& spec, const Model& model);

// [s] rough wall time of one node-step of the explicit step (measured, sanity.cpp).
inline constexpr double kSecondsPerNodeStep = 2.0e-7;
inline constexpr double kManyNodeSteps = 1e12;
// The plan: a ParaView interval shorter than the time step, more than 10^12 node-steps.
std::vector<std::string> plan_warnings(const ScenarioSpec& spec, const Model& model,
                                       std::int64_t step_count);

}  // namespace stemdem
