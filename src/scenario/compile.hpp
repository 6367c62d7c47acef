#pragma once
// ScenarioSpec -> immutable Model + initial State, compiled once. Checks the rules across keys and
// entries first (check_scenario_rules, rules.hpp), then those that need the model (node
// selectors against the stems' nodes, a degree of freedom driven twice, the segment count, the
// time step against the stability limit), and throws InputError pointing at the user's file,
// line and key. The ranges of single keys are the parser's: a spec built in code must keep to
// those of spec.hpp.
#include <optional>
#include <vector>

#include "physics/model.hpp"
#include "physics/settle.hpp"
#include "physics/state.hpp"
#include "physics/timestep.hpp"
#include "scenario/spec.hpp"
#include "scenario/verdict_line.hpp"

namespace stemdem {

// The node(s) reported as "load" and "deflection": load is the force their drives (reactions of
// their prescribed/blocked DOFs) and their point loads apply to them, summed, along `direction`;
// deflection is the mean of their displacements along `direction` (one node: its displacement).
struct Probe {
  std::string name;                       // "" for the main probe; [[output.probes]]: its name
  int body = -1;                          // a body probe: index into Model::bodies, else -1
  NodeIndex node = 0;                     // the first of nodes
  std::vector<NodeIndex> nodes;           // every node summed (node probes: at least one)
  Vec3 direction = Vec3(0.0, 0.0, -1.0);  // unit
  int constrained_index = -1;             // of node, into Model::constrained_nodes, -1 if none
  std::vector<int> constrained;           // of every node, into Model::constrained_nodes
  std::vector<int> loads;                 // indices into Model::loads acting on the nodes
};

struct CompiledScenario {
  // As read, for the record, with its [[structures]] expanded into the entries they generate
  // (scenario/layout.hpp): what was compiled.
  ScenarioSpec spec;
  std::size_t structure_count = 0;  // [[structures]] entries expanded into spec
  std::optional<SettleReport> settling;  // [simulation] settling_time: how the settling ended
  Model model;
  State initial_state;     // ready to step (initialize_dynamics done)
  double duration = 0.0;   // [s]
  std::int64_t step_count = 0;
  double history_interval = 0.0;             // [s]
  std::optional<double> stop_after_failure;  // [s]
  bool bond_history = true;           // [output] bond_history: bond samples taken, bond_history.csv
  double bond_history_interval = 0.0;  // [s] between bond samples, at least; 0: every history row
  SolverKind solver = SolverKind::Dynamic;   // [simulation] solver (run/equilibrium.hpp: static)
  StabilityLimit stability;
  bool automatic_time_step = true;
  // [s] the automatic step's bound from resolving contacts (contact_resolution_time_step), and
  // whether it, not the stability limit, set the automatic step.
  double contact_resolution_step = 0.0;
  bool step_set_by_contacts = false;
  std::optional<Probe> probe;
  std::vector<Probe> extra_probes;  // [[output.probes]], in file order
  // How each rock's run is judged (scenario/verdict_line.hpp); none: no verdict.
  std::optional<VerdictRules> verdict;
  // What is well-formed but most likely not meant (scenario/sanity.hpp): printed by the command
  // line, listed in summary.json "warnings".
  std::vector<std::string> warnings;
};

struct CompileOptions {
  // [bytes] the memory a model may need (scenario/sanity.hpp: its estimate); absent: what the
  // machine has available (--max-memory).
  std::optional<double> max_memory;
};

// Expands the [[structures]] first (expand_structures), then compiles the plain entries; with a
// settling_time, the initial state is the settled state (physics/settle.hpp). A model whose
// memory estimate exceeds options.max_memory (else the machine's available memory) is refused
// before it is allocated, and again once the history's rows are known.
CompiledScenario compile(const ScenarioSpec& spec, const CompileOptions& options = {});

// Node index of a selector on a compiled model: its stem by name, and exactly one of `node` (in
// range of the stem's nodes) or `at`. InputError at key.stem, key.node or key.at otherwise.
NodeIndex resolve_node(const Model& model, const NodeSelectorSpec& selector, const std::string& key);

}  // namespace stemdem
