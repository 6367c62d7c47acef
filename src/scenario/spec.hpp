#pragma once
// The editable scenario: what a user writes in a TOML file, checked field by field but not yet
// compiled. compile() (compile.hpp) turns it into an immutable Model plus an initial State.
// Every item keeps the SourceLocation it came from, and the parser records where each of its keys
// was written (KeyLocations), so that the rules across keys and entries (scenario/rules.hpp) can
// point at the user's file, line and key.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/names.hpp"
#include "core/types.hpp"
#include "physics/clump.hpp"

namespace stemdem {

// Where each key of a spec item was written (the location of its value). The parser fills it; an
// item built in code has none, and a message about it falls back to the item's `where`.
struct KeyLocations {
  std::vector<std::pair<std::string, SourceLocation>> keys;

  void add(std::string_view key, SourceLocation where) {
    keys.emplace_back(std::string(key), std::move(where));
  }
  // The location of `key`, or nullptr when it was not written.
  const SourceLocation* find(std::string_view key) const {
    for (const auto& [name, where] : keys)
      if (name == key) return &where;
    return nullptr;
  }
};

// Each enum of the spec has one name table (core/names.hpp: NamedValue), which the parser reads
// and the writer writes (never an index into a list of names).

// A history given as points: linear in between, constant outside (PiecewiseLinear).
struct HistorySpec {
  std::vector<double> times;   // [s], strictly increasing, at least one point
  std::vector<double> values;  // same size as times; unit depends on the use
  SourceLocation where;
};

// Fractions of critical damping of each bond mode (0 = undamped).
struct BondDampingSpec {
  double normal = 0.0;
  double shear = 0.0;
  double twist = 0.0;
  double bending = 0.0;
};

struct MaterialSpec {
  std::string name;                           // the table name, [materials.NAME]
  double youngs_modulus = 0.0;                // E, MOE [Pa], > 0
  std::optional<double> shear_modulus;        // G [Pa], > 0; default E/16 (wood along the grain)
  double density = 0.0;                       // rho [kg/m^3], > 0
  double modulus_of_rupture = 0.0;            // MOR [Pa], > 0
  // Elastic-limit stress sigma_el: exactly one of the two keys. 0 < sigma_el < MOR.
  std::optional<double> elastic_limit;        // sigma_el [Pa]
  std::optional<double> elastic_limit_ratio;  // sigma_el / MOR, in (0, 1)
  double alpha_nl = 0.0;                      // k_NL / k_Elast, in [0, 1)
  double alpha_unld = 1.0;                    // k_Unld / k_Elast, > alpha_nl
  double shear_factor = 0.89;                 // Timoshenko kappa of a circle, in (0, 1]
  BondDampingSpec damping;                    // [materials.NAME.damping]
  SourceLocation where;
  KeyLocations key_where;
};

struct StemSpec {
  std::string name;                  // unique
  std::string material;              // a key of [materials]
  Vec3 start = Vec3::Zero();         // [m]
  std::optional<Vec3> end;           // [m]; or direction + length
  std::optional<Vec3> direction;     // non-zero, normalised by compile
  std::optional<double> length;      // [m], > 0
  // Diameter: either `diameter`, or `base_diameter` and `top_diameter` (linear taper from start
  // to end). [m], > 0.
  std::optional<double> diameter;
  std::optional<double> base_diameter;
  std::optional<double> top_diameter;
  // Discretisation: exactly one of `segments` (1 to 10 million) or `segment_length` [m] (> 0;
  // rounded to the nearest whole number of segments, at least 1, at most 10 million).
  std::optional<int> segments;
  std::optional<double> segment_length;
  SourceLocation where;
  KeyLocations key_where;
};

// Which node: a stem and either a node index (0-based; negative counts from the end, -1 = last)
// or a position `at` as a fraction of the stem's length in [0, 1] (the nearest node is taken).
// compile() checks the index against the stem's node count (resolve_node).
struct NodeSelectorSpec {
  std::string stem;
  std::optional<int> node;
  std::optional<double> at;
  // Of the keys' names: "" for stem, node, at; "to_" for a cable's other end (to_stem, ...).
  std::string key_prefix;
  SourceLocation where;
  KeyLocations key_where;  // under the keys' names, prefix included
};

// [[supports]]: blocked degrees of freedom of a node (world frame).
struct SupportSpec {
  NodeSelectorSpec node;
  std::vector<Dof> fixed;  // from names "x","y","z","rx","ry","rz", or "all", "translations", "rotations"
  SourceLocation where;
};

// [[motions]]: a prescribed motion of one degree of freedom of a node, as a displacement
// [m or rad] history or a velocity [m/s or rad/s] history (exactly one of the two), relative to
// the initial position/orientation.
struct MotionSpec {
  NodeSelectorSpec node;
  Dof dof = Dof::X;
  std::optional<HistorySpec> displacement;
  std::optional<HistorySpec> velocity;
  SourceLocation where;
  KeyLocations key_where;
};

// [[loads]]: a point force [N] and/or moment [N·m] on a node (world frame), multiplied by an
// optional `ramp` history (dimensionless; default 1 at all times).
struct LoadSpec {
  NodeSelectorSpec node;
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
  std::optional<HistorySpec> ramp;
  SourceLocation where;
};

// [[initial_velocities]]: initial velocity of nodes of a stem: all of them, or one node.
struct InitialVelocitySpec {
  std::string stem;
  std::optional<NodeSelectorSpec> node;  // absent: every node of the stem
  Vec3 velocity = Vec3::Zero();          // [m/s]
  Vec3 angular_velocity = Vec3::Zero();  // [rad/s]
  SourceLocation where;
  KeyLocations key_where;
};

// [[anchors]]: root-soil anchorage of a node (a stump's or a standing tree's base; docs/model.md
// section 11). While intact it holds the node's translations and resists its overturning
// rotation with an elasto-plastic spring; at the failure rotation it lets go (uprooting). The
// values depend on the soil and the tree: all but plastic_stiffness are required.
struct AnchorSpec {
  NodeSelectorSpec node;
  double stiffness = 0.0;          // k_root [N·m/rad], > 0
  double yield_moment = 0.0;       // M_y [N·m], > 0
  double plastic_stiffness = 0.0;  // k_p [N·m/rad], >= 0 and < stiffness; 0: perfectly plastic
  double failure_rotation = 0.0;   // phi_f [rad], > yield_moment / stiffness
  SourceLocation where;
  KeyLocations key_where;
};

// [[cables]]: an axial spring acting in tension only between a node and either another node
// (`to_stem` with `to_node` or `to_at`) or a fixed point `anchor_point` (exactly one of the two).
// It breaks, once, when its force reaches breaking_force.
struct CableSpec {
  NodeSelectorSpec node;
  std::optional<NodeSelectorSpec> to;  // the other end's node (key_prefix "to_")
  std::optional<Vec3> anchor_point;    // [m] or the fixed other end
  double stiffness = 0.0;              // k = E A / L [N/m], > 0
  double breaking_force = 0.0;         // [N], > 0
  std::optional<double> rest_length;   // L0 [m], > 0; absent: the initial distance of the ends
  // Pushes as well as pulls (a link, a pin's bracket): F = k (d - L0) either way, breaking at
  // |F| = breaking_force. Default false: a cable, tension only.
  bool bilateral = false;
  SourceLocation where;
  KeyLocations key_where;
};

// The Cundall factor of the settling when settling_damping is absent: strong, so that the logs
// come to rest within a few tenths of a second of settling.
inline constexpr double kDefaultSettlingDamping = 0.8;

// How the model is solved (docs/model.md, "Static solver"): explicit dynamics, or a sequence of
// equilibria along the load and displacement histories (Newton iterations, run/equilibrium.hpp).
enum class SolverKind { Dynamic, Static };

inline constexpr std::array<NamedValue<SolverKind>, 2> kSolverNames{{
    {SolverKind::Dynamic, "dynamic"},
    {SolverKind::Static, "static"},
}};

struct SimulationSpec {
  SolverKind solver = SolverKind::Dynamic;     // "dynamic" (default) or "static"
  double duration = 0.0;                       // [s], > 0, required
  std::optional<double> time_step;             // [s], > 0; absent or "auto": automatic
  double time_step_safety = 0.2;               // fraction of the stability limit, in (0, 1]
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);        // [m/s^2]
  double local_damping = 0.0;                  // Cundall lambda, in [0, 1)
  // Stop this long [s] after the first bond failure (>= 0); absent: run the whole duration.
  std::optional<double> stop_after_failure;
  // Settling before t = 0 (physics/settle.hpp): this long [s] > 0 under gravity with Cundall
  // damping settling_damping (in [0, 1); absent: 0.8), free rocks held still and out of contact;
  // the settled state is the run's initial state. Absent: no settling.
  std::optional<double> settling_time;
  std::optional<double> settling_damping;
  SourceLocation where;
  KeyLocations key_where;
};

// [[bodies]]: a rigid body. Spheres and clumps of spheres (rock blocks, impactors) move freely
// under gravity and contact forces (turning with their full inertia tensor), or are fixed, or
// follow a prescribed velocity; planes (ground, slopes), terrains (an ESRI ASCII height grid) and
// cylinders (test supports, press noses, drop-weight noses) are fixed or prescribed, or free
// (cylinders: translation only, e.g. a guided drop weight).
enum class BodyShapeSpec { Sphere, Plane, Cylinder, Clump, Terrain };
enum class BodyMotionSpec { Free, Fixed, Prescribed };

inline constexpr std::array<NamedValue<BodyShapeSpec>, 5> kBodyShapeNames{{
    {BodyShapeSpec::Sphere, "sphere"},
    {BodyShapeSpec::Plane, "plane"},
    {BodyShapeSpec::Cylinder, "cylinder"},
    {BodyShapeSpec::Clump, "clump"},
    {BodyShapeSpec::Terrain, "terrain"},
}};
inline constexpr std::array<NamedValue<ClumpPreset>, 3> kClumpPresetNames{{
    {ClumpPreset::Elongated, "elongated"},
    {ClumpPreset::Platy, "platy"},
    {ClumpPreset::Box, "box"},
}};
inline constexpr std::array<NamedValue<BodyMotionSpec>, 3> kBodyMotionNames{{
    {BodyMotionSpec::Free, "free"},
    {BodyMotionSpec::Fixed, "fixed"},
    {BodyMotionSpec::Prescribed, "prescribed"},
}};

struct BodySpec {
  std::string name;                    // unique among bodies
  BodyShapeSpec shape = BodyShapeSpec::Sphere;
  std::string material;                // contact material name (any label; see [[contact_laws]])
  Vec3 position = Vec3::Zero();        // [m] sphere centre, a point of the plane, cylinder centre
  std::optional<double> radius;        // [m] > 0, sphere and cylinder
  std::optional<Vec3> normal;          // plane: outward unit normal (non-zero, normalised)
  std::optional<Vec3> axis;            // cylinder: axis direction (non-zero, normalised)
  std::optional<double> length;        // [m] > 0, cylinder length along its axis
  // Clump: its spheres `spheres = [[x, y, z, r], ...]` [m] in the clump's own frame, whose origin
  // is `position`; or a `preset` shape with its `semi_axes` [m] (physics/clump.hpp). Turned from
  // that frame by `rotation_angle` [deg] about `rotation_axis`.
  std::vector<ClumpSphere> spheres;
  std::optional<ClumpPreset> preset;
  std::optional<Vec3> semi_axes;
  std::optional<Vec3> rotation_axis;
  double rotation_angle = 0.0;  // [deg]
  // Terrain: an ESRI ASCII grid file, as written (relative to the scenario file's folder), and
  // where it was found; `position` is added to its coordinates.
  std::string grid;
  std::string grid_path;
  // Mass of a free body: exactly one of mass [kg] > 0 or density [kg/m^3] > 0 (sphere:
  // 4/3 pi R^3 rho; cylinder: pi R^2 length rho).
  std::optional<double> mass;
  std::optional<double> density;
  BodyMotionSpec motion = BodyMotionSpec::Fixed;  // "free", "fixed" (default), "prescribed"
  Vec3 velocity = Vec3::Zero();          // [m/s] initial (free bodies)
  Vec3 angular_velocity = Vec3::Zero();  // [rad/s] initial (free spheres)
  std::optional<double> drop_height;     // [m] >= 0: adds sqrt(2 |g| h) along gravity (free)
  std::vector<Dof> fixed;                // free bodies: blocked DOFs (a guided drop weight)
  // Prescribed bodies: velocity histories [m/s] of x, y, z (absent axis: not moving along it).
  std::optional<HistorySpec> velocity_x, velocity_y, velocity_z;
  SourceLocation where;
  KeyLocations key_where;
};

// [[contact_laws]]: the law between two contact materials (a stem's contact material is the name
// of its [materials] entry; a body's is its `material`). Pairs without a law do not touch.
enum class NormalLawSpec { Linear, Hertz, Hysteretic };

inline constexpr std::array<NamedValue<NormalLawSpec>, 3> kNormalLawNames{{
    {NormalLawSpec::Linear, "linear"},
    {NormalLawSpec::Hertz, "hertz"},
    {NormalLawSpec::Hysteretic, "hysteretic"},
}};

struct ContactLawSpec {
  std::string material_a, material_b;  // `materials = ["steel", "fresh_spruce"]` (may be equal)
  NormalLawSpec law = NormalLawSpec::Linear;
  std::optional<double> stiffness;            // linear k, hysteretic loading k1 [N/m] > 0
  std::optional<double> unloading_stiffness;  // hysteretic k2 [N/m] > stiffness
  std::optional<double> effective_modulus;    // hertz E* [Pa] > 0
  double restitution = 1.0;                   // linear, hertz: (0, 1]
  double friction = 0.0;                      // Coulomb mu >= 0
  double tangential_ratio = 0.5;              // k_t / k_n, in [0, 1]
  std::optional<double> rolling_resistance;   // mu_r >= 0 (absent: 0): torque cap mu_r R* F_n
  std::optional<double> rolling_damping;      // eta_r in [0, 1] (absent: 0); needs rolling_resistance
  SourceLocation where;
  KeyLocations key_where;
};

// The node or body whose drive force and displacement are reported as "load" and "deflection".
// A node selector (`stem` + `node`/`at`), or `body = "name"`: then the load is the contact force
// the body applies to the rest along `direction`, and the deflection its displacement along it;
// or `stem` + `nodes = [i, j, ...]`: the load is the sum of those nodes' reactions and point
// loads along `direction`, the deflection the mean of their displacements along it.
struct ProbeSpec {
  std::string name;  // [[output.probes]] only: a unique name (history load_NAME, deflection_NAME)
  std::optional<std::string> body;
  NodeSelectorSpec node;
  std::vector<int> nodes;  // node indices of node.stem (negative: from the end); empty: node
  Vec3 direction = Vec3(0.0, 0.0, -1.0);  // non-zero; normalised by compile
  SourceLocation where;
  KeyLocations key_where;
};

// Encoding of the ParaView (.vtp) data arrays: base64 binary (compact) or ASCII (readable).
enum class VtkFormat { Binary, Ascii };

inline constexpr std::array<NamedValue<VtkFormat>, 2> kVtkFormatNames{{
    {VtkFormat::Binary, "binary"},
    {VtkFormat::Ascii, "ascii"},
}};

struct OutputSpec {
  std::optional<double> history_interval;  // [s], > 0; absent: about 2000 rows over the run
  std::optional<ProbeSpec> probe;          // absent: load and deflection columns are zero
  std::vector<ProbeSpec> probes;           // [[output.probes]]: more probes, each named
  // Simulated time [s] between checkpoints (DIR/checkpoint.bin), > 0; absent: none.
  std::optional<double> checkpoint_interval;
  // ParaView output (DIR/paraview/stems.pvd + one .vtp per step) every vtk_interval [s] (> 0);
  // absent: none.
  std::optional<double> vtk_interval;
  VtkFormat vtk_format = VtkFormat::Binary;  // "binary" (default) or "ascii"
  bool bond_history = true;  // false: no bond_history.csv, no bond samples taken
  // Simulated time [s] between bond_history.csv rows, at least (> 0); absent: every history row.
  std::optional<double> bond_history_interval;
  SourceLocation where;
};

// [verdict]: how each rock's run is judged against the structure (docs/model.md section 12):
// "stopped", "passed", "left_domain" or "undecided". Optional: a scenario with a rock and stems is
// judged with these defaults; one without stems only with this table (and its line_point).
struct VerdictSpec {
  double stop_speed = 0.5;  // [m/s] > 0: a rock slower than this is at rest
  double stop_time = 1.0;   // [s] > 0: at rest this long (to the end of the run): stopped
  // Horizontal [x, y], non-zero (normalised); absent: the ground's steepest descent.
  std::optional<Vec2> downhill_direction;
  // [m] a point [x, y] of the line; absent: the stems' most downhill point at the start.
  std::optional<Vec2> line_point;
  // [m] moves the stems' line downhill (> 0) or upslope (< 0); not with line_point.
  std::optional<double> line_offset;
  // [m] [xmin, xmax, ymin, ymax], xmin < xmax, ymin < ymax: a rock whose centre leaves it has
  // left the domain (as one that leaves the terrain grid's extent).
  std::optional<std::array<double, 4>> domain;
  SourceLocation where;
  KeyLocations key_where;
};

// [[structures]]: a layout generator (scenario/layout.hpp) expanded by compile() into plain
// [[stems]], [[anchors]], [[cables]] and [[bodies]] entries. kind = "felled_logs": logs lying
// across the slope on the ground, each held by stumps on its downhill side.
enum class StructureKind { FelledLogs };
enum class StumpKind { Anchored, Rigid };
enum class AttachmentKind { None, Cable, Pin };

inline constexpr std::array<NamedValue<StructureKind>, 1> kStructureKindNames{{
    {StructureKind::FelledLogs, "felled_logs"},
}};
inline constexpr std::array<NamedValue<StumpKind>, 2> kStumpKindNames{{
    {StumpKind::Anchored, "anchored"},
    {StumpKind::Rigid, "rigid"},
}};
inline constexpr std::array<NamedValue<AttachmentKind>, 3> kAttachmentKindNames{{
    {AttachmentKind::None, "none"},
    {AttachmentKind::Cable, "cable"},
    {AttachmentKind::Pin, "pin"},
}};

struct StructureSpec {
  std::string name;                    // prefix of the generated entries' names
  StructureKind kind = StructureKind::FelledLogs;
  std::string material;                // the logs' [materials] entry
  std::optional<std::string> ground;   // the plane or terrain body; absent: the only one
  std::optional<int> log_count;        // >= 1, required
  double log_length = 0.0;             // [m] > 0, along the axis, required
  // Diameter: `diameter`, or `butt_diameter` (at the log's start) and `top_diameter` [m] > 0.
  std::optional<double> diameter;
  std::optional<double> butt_diameter;
  std::optional<double> top_diameter;
  double segment_length = 0.5;         // [m] > 0, of logs and stumps (rounded per stem)
  std::optional<double> spacing;       // [m] > 0, horizontal, along the downhill direction
  double angle = 0.0;                  // [deg] in (-90, 90), of the logs to the contour line
  std::array<double, 2> position{};     // [m] x, y of the lowest log's centre, required
  std::optional<std::array<double, 2>> downhill;  // horizontal, non-zero; absent: steepest descent
  // Stumps: `stumps_per_log` (default 2, evenly spread) or their `stump_offsets` [m] along the
  // log from its centre (towards its end positive), |offset| <= log_length / 2.
  std::optional<int> stumps_per_log;
  std::vector<double> stump_offsets;
  StumpKind stump_kind = StumpKind::Anchored;
  std::optional<double> stump_diameter;      // [m] > 0, required with stumps
  std::optional<double> stump_height;        // [m] > 0, top above the ground, required with stumps
  std::optional<std::string> stump_material; // absent: material
  std::optional<AnchorSpec> anchor;          // anchored stumps: the roots (no node selector)
  AttachmentKind attachment = AttachmentKind::None;
  // Cable (tension only) or pin (a bilateral cable: a link that holds the distance both ways).
  std::optional<double> attachment_stiffness;       // [N/m] > 0, cable or pin
  std::optional<double> attachment_breaking_force;  // [N] > 0, cable or pin
  SourceLocation where;
  KeyLocations key_where;
};

struct ScenarioSpec {
  std::string file;          // where it was read from ("<default>" for the built-in one)
  std::string name;          // [scenario] name
  std::string description;   // [scenario] description
  SimulationSpec simulation;
  std::vector<MaterialSpec> materials;
  std::vector<StemSpec> stems;
  std::vector<SupportSpec> supports;
  std::vector<MotionSpec> motions;
  std::vector<LoadSpec> loads;
  std::vector<InitialVelocitySpec> initial_velocities;
  std::vector<AnchorSpec> anchors;
  std::vector<CableSpec> cables;
  std::vector<BodySpec> bodies;
  std::vector<ContactLawSpec> contact_laws;
  std::vector<StructureSpec> structures;  // compile() expands them (scenario/layout.hpp)
  OutputSpec output;
  std::optional<VerdictSpec> verdict;
};

}  // namespace stemdem
