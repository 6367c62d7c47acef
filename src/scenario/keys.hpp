#pragma once
// The keys of each table of a scenario file, declared once: one row per key with the spec member
// it fills, its unit and its valid range. The parser (parse.cpp) reads a table through its rows,
// the list of allowed keys and the suggestions for misspelt ones included; the writer (write.cpp)
// writes through the same rows; a test holds docs/scenario.md to them. Keys that are more than a
// value (names, choices from an enum, sub-tables, the node selector) are read and written by hand
// beside the rows. The rules across keys (exactly one of two, elastic limit below MOR, ...) are
// not here but in rules.hpp.
#include <array>
#include <optional>
#include <string_view>
#include <variant>
#include <vector>

#include "scenario/spec.hpp"
#include "scenario/toml_reader.hpp"

namespace stemdem {

// The spec member a key fills. A plain member keeps the spec's default when the key is absent
// (unless the row is required); an optional one stays empty.
template <typename Spec>
using KeyMember =
    std::variant<double Spec::*, std::optional<double> Spec::*, Vec3 Spec::*,
                 std::optional<Vec3> Spec::*, std::optional<int> Spec::*,
                 std::optional<HistorySpec> Spec::*, std::vector<Dof> Spec::*>;

template <typename Spec>
struct KeyRow {
  std::string_view name;
  KeyMember<Spec> member;
  std::string_view unit = {};  // SI, "" when dimensionless; of the values for a history
  toml_reader::Range range = toml_reader::kAnyNumber;  // numbers, and integers (whole bounds)
  bool nonzero = false;                                // vectors
  bool required = false;
  // Whether the key belongs to this entry, by its shape, motion or law (nullptr: always). A key
  // that does not is an error when read, and is not written.
  bool (*applies)(const Spec&) = nullptr;
};

namespace keys {

using toml_reader::kClosedUnit;
using toml_reader::kHalfOpenUnit;
using toml_reader::kLeftOpenUnit;
using toml_reader::kNonNegative;
using toml_reader::kOpenUnit;
using toml_reader::kPositive;
using toml_reader::Range;

// At most 10 million segments per stem (a bigger model would not fit in memory anyway); compile()
// holds the count that segment_length gives to the same bound.
inline constexpr Range kSegmentCount{.lo = 1.0, .hi = 1e7};

constexpr bool free_body(const BodySpec& b) { return b.motion == BodyMotionSpec::Free; }
constexpr bool clump(const BodySpec& b) { return b.shape == BodyShapeSpec::Clump; }

}  // namespace keys

// [simulation]; and by hand: time_step ("auto" or a number).
inline constexpr auto kSimulationKeys = std::to_array<KeyRow<SimulationSpec>>({
    {.name = "duration", .member = &SimulationSpec::duration, .unit = "s",
     .range = keys::kPositive, .required = true},
    {.name = "time_step_safety", .member = &SimulationSpec::time_step_safety,
     .range = keys::kLeftOpenUnit},
    {.name = "gravity", .member = &SimulationSpec::gravity, .unit = "m/s^2"},
    {.name = "local_damping", .member = &SimulationSpec::local_damping,
     .range = keys::kHalfOpenUnit},
    {.name = "stop_after_failure", .member = &SimulationSpec::stop_after_failure, .unit = "s",
     .range = keys::kNonNegative},
    {.name = "settling_time", .member = &SimulationSpec::settling_time, .unit = "s",
     .range = keys::kPositive},
    {.name = "settling_damping", .member = &SimulationSpec::settling_damping,
     .range = keys::kHalfOpenUnit},
});

// [materials.NAME.damping]: fractions of critical damping.
inline constexpr auto kDampingKeys = std::to_array<KeyRow<BondDampingSpec>>({
    {.name = "normal", .member = &BondDampingSpec::normal, .range = keys::kClosedUnit},
    {.name = "shear", .member = &BondDampingSpec::shear, .range = keys::kClosedUnit},
    {.name = "twist", .member = &BondDampingSpec::twist, .range = keys::kClosedUnit},
    {.name = "bending", .member = &BondDampingSpec::bending, .range = keys::kClosedUnit},
});

// [materials.NAME]; and by hand: damping (kDampingKeys).
inline constexpr auto kMaterialKeys = std::to_array<KeyRow<MaterialSpec>>({
    {.name = "youngs_modulus", .member = &MaterialSpec::youngs_modulus, .unit = "Pa",
     .range = keys::kPositive, .required = true},
    {.name = "shear_modulus", .member = &MaterialSpec::shear_modulus, .unit = "Pa",
     .range = keys::kPositive},
    {.name = "density", .member = &MaterialSpec::density, .unit = "kg/m^3",
     .range = keys::kPositive, .required = true},
    {.name = "modulus_of_rupture", .member = &MaterialSpec::modulus_of_rupture, .unit = "Pa",
     .range = keys::kPositive, .required = true},
    {.name = "elastic_limit", .member = &MaterialSpec::elastic_limit, .unit = "Pa",
     .range = keys::kPositive},
    {.name = "elastic_limit_ratio", .member = &MaterialSpec::elastic_limit_ratio,
     .range = keys::kOpenUnit},
    {.name = "alpha_nl", .member = &MaterialSpec::alpha_nl, .range = keys::kHalfOpenUnit},
    {.name = "alpha_unld", .member = &MaterialSpec::alpha_unld, .range = keys::kPositive},
    {.name = "shear_factor", .member = &MaterialSpec::shear_factor,
     .range = keys::kLeftOpenUnit},
});

// [[stems]]; and by hand: name, material.
inline constexpr auto kStemKeys = std::to_array<KeyRow<StemSpec>>({
    {.name = "start", .member = &StemSpec::start, .unit = "m", .required = true},
    {.name = "end", .member = &StemSpec::end, .unit = "m"},
    {.name = "direction", .member = &StemSpec::direction, .nonzero = true},
    {.name = "length", .member = &StemSpec::length, .unit = "m", .range = keys::kPositive},
    {.name = "diameter", .member = &StemSpec::diameter, .unit = "m", .range = keys::kPositive},
    {.name = "base_diameter", .member = &StemSpec::base_diameter, .unit = "m",
     .range = keys::kPositive},
    {.name = "top_diameter", .member = &StemSpec::top_diameter, .unit = "m",
     .range = keys::kPositive},
    {.name = "segments", .member = &StemSpec::segments, .range = keys::kSegmentCount},
    {.name = "segment_length", .member = &StemSpec::segment_length, .unit = "m",
     .range = keys::kPositive},
});

// The node selector of [[supports]], [[motions]], [[loads]], [[initial_velocities]] and the
// probe, read by hand (NodeSelectorSpec).
inline constexpr std::array<std::string_view, 3> kSelectorKeys = {"stem", "node", "at"};

// [[supports]]; and the node selector.
inline constexpr auto kSupportKeys = std::to_array<KeyRow<SupportSpec>>({
    {.name = "fixed", .member = &SupportSpec::fixed, .required = true},
});

// [[loads]]; and the node selector. At least one of force and moment (the parser: the spec
// cannot tell an absent force from a zero one).
inline constexpr auto kLoadKeys = std::to_array<KeyRow<LoadSpec>>({
    {.name = "force", .member = &LoadSpec::force, .unit = "N"},
    {.name = "moment", .member = &LoadSpec::moment, .unit = "N m"},
    {.name = "ramp", .member = &LoadSpec::ramp},
});

// [[initial_velocities]]; and the node selector (node and at optional).
inline constexpr auto kInitialVelocityKeys = std::to_array<KeyRow<InitialVelocitySpec>>({
    {.name = "velocity", .member = &InitialVelocitySpec::velocity, .unit = "m/s"},
    {.name = "angular_velocity", .member = &InitialVelocitySpec::angular_velocity,
     .unit = "rad/s"},
});

// [[anchors]]; and the node selector. No defaults but plastic_stiffness: the values depend on
// the soil and the tree (docs/model.md section 11).
inline constexpr auto kAnchorKeys = std::to_array<KeyRow<AnchorSpec>>({
    {.name = "stiffness", .member = &AnchorSpec::stiffness, .unit = "N m/rad",
     .range = keys::kPositive, .required = true},
    {.name = "yield_moment", .member = &AnchorSpec::yield_moment, .unit = "N m",
     .range = keys::kPositive, .required = true},
    {.name = "plastic_stiffness", .member = &AnchorSpec::plastic_stiffness, .unit = "N m/rad",
     .range = keys::kNonNegative},
    {.name = "failure_rotation", .member = &AnchorSpec::failure_rotation, .unit = "rad",
     .range = keys::kPositive, .required = true},
});

// [[cables]]; and by hand: the node selector, and the other end's (to_stem, to_node, to_at).
inline constexpr std::array<std::string_view, 3> kCableEndKeys = {"to_stem", "to_node", "to_at"};
inline constexpr auto kCableKeys = std::to_array<KeyRow<CableSpec>>({
    {.name = "anchor_point", .member = &CableSpec::anchor_point, .unit = "m"},
    {.name = "stiffness", .member = &CableSpec::stiffness, .unit = "N/m",
     .range = keys::kPositive, .required = true},
    {.name = "breaking_force", .member = &CableSpec::breaking_force, .unit = "N",
     .range = keys::kPositive, .required = true},
    {.name = "rest_length", .member = &CableSpec::rest_length, .unit = "m",
     .range = keys::kPositive},
});

// [[bodies]]; and by hand: name, shape, material, motion.
inline constexpr auto kBodyKeys = std::to_array<KeyRow<BodySpec>>({
    {.name = "position", .member = &BodySpec::position, .unit = "m", .required = true},
    {.name = "radius", .member = &BodySpec::radius, .unit = "m", .range = keys::kPositive,
     .applies = [](const BodySpec& b) {
       return b.shape == BodyShapeSpec::Sphere || b.shape == BodyShapeSpec::Cylinder;
     }},
    {.name = "normal", .member = &BodySpec::normal, .nonzero = true,
     .applies = [](const BodySpec& b) { return b.shape == BodyShapeSpec::Plane; }},
    {.name = "axis", .member = &BodySpec::axis, .nonzero = true,
     .applies = [](const BodySpec& b) { return b.shape == BodyShapeSpec::Cylinder; }},
    {.name = "length", .member = &BodySpec::length, .unit = "m", .range = keys::kPositive,
     .applies = [](const BodySpec& b) { return b.shape == BodyShapeSpec::Cylinder; }},
    {.name = "semi_axes", .member = &BodySpec::semi_axes, .unit = "m", .applies = keys::clump},
    {.name = "rotation_axis", .member = &BodySpec::rotation_axis, .nonzero = true,
     .applies = keys::clump},
    {.name = "rotation_angle", .member = &BodySpec::rotation_angle, .unit = "deg",
     .applies = keys::clump},
    {.name = "mass", .member = &BodySpec::mass, .unit = "kg", .range = keys::kPositive,
     .applies = keys::free_body},
    {.name = "density", .member = &BodySpec::density, .unit = "kg/m^3",
     .range = keys::kPositive, .applies = keys::free_body},
    {.name = "velocity", .member = &BodySpec::velocity, .unit = "m/s",
     .applies = keys::free_body},
    // A free cylinder only translates.
    {.name = "angular_velocity", .member = &BodySpec::angular_velocity, .unit = "rad/s",
     .applies = [](const BodySpec& b) {
       return keys::free_body(b) && (b.shape == BodyShapeSpec::Sphere || keys::clump(b));
     }},
    {.name = "drop_height", .member = &BodySpec::drop_height, .unit = "m",
     .range = keys::kNonNegative, .applies = keys::free_body},
    {.name = "fixed", .member = &BodySpec::fixed, .applies = keys::free_body},
    {.name = "velocity_x", .member = &BodySpec::velocity_x, .unit = "m/s",
     .applies = [](const BodySpec& b) { return b.motion == BodyMotionSpec::Prescribed; }},
    {.name = "velocity_y", .member = &BodySpec::velocity_y, .unit = "m/s",
     .applies = [](const BodySpec& b) { return b.motion == BodyMotionSpec::Prescribed; }},
    {.name = "velocity_z", .member = &BodySpec::velocity_z, .unit = "m/s",
     .applies = [](const BodySpec& b) { return b.motion == BodyMotionSpec::Prescribed; }},
});

// [[contact_laws]]; and by hand: materials, law.
inline constexpr auto kContactLawKeys = std::to_array<KeyRow<ContactLawSpec>>({
    {.name = "stiffness", .member = &ContactLawSpec::stiffness, .unit = "N/m",
     .range = keys::kPositive,
     .applies = [](const ContactLawSpec& c) { return c.law != NormalLawSpec::Hertz; }},
    {.name = "unloading_stiffness", .member = &ContactLawSpec::unloading_stiffness,
     .unit = "N/m", .range = keys::kPositive,
     .applies = [](const ContactLawSpec& c) { return c.law == NormalLawSpec::Hysteretic; }},
    {.name = "effective_modulus", .member = &ContactLawSpec::effective_modulus, .unit = "Pa",
     .range = keys::kPositive,
     .applies = [](const ContactLawSpec& c) { return c.law == NormalLawSpec::Hertz; }},
    // A hysteretic law's restitution is sqrt(stiffness / unloading_stiffness).
    {.name = "restitution", .member = &ContactLawSpec::restitution,
     .range = keys::kLeftOpenUnit,
     .applies = [](const ContactLawSpec& c) { return c.law != NormalLawSpec::Hysteretic; }},
    {.name = "friction", .member = &ContactLawSpec::friction, .range = keys::kNonNegative},
    {.name = "tangential_ratio", .member = &ContactLawSpec::tangential_ratio,
     .range = keys::kClosedUnit},
    {.name = "rolling_resistance", .member = &ContactLawSpec::rolling_resistance,
     .range = keys::kNonNegative},
    {.name = "rolling_damping", .member = &ContactLawSpec::rolling_damping,
     .range = keys::kClosedUnit},
});

// [[structures]]; and by hand: name, kind, material, ground, position, downhill, stump_offsets,
// stump_kind, stump_material, anchor (kAnchorKeys), attachment.
namespace keys {
inline constexpr Range kLogCount{.lo = 1.0, .hi = 1000.0};
inline constexpr Range kStumpCount{.lo = 0.0, .hi = 100.0};
inline constexpr Range kAngleToContour{.lo = -90.0, .hi = 90.0, .lo_open = true, .hi_open = true};
}  // namespace keys
inline constexpr auto kStructureKeys = std::to_array<KeyRow<StructureSpec>>({
    {.name = "log_count", .member = &StructureSpec::log_count, .range = keys::kLogCount,
     .required = true},
    {.name = "log_length", .member = &StructureSpec::log_length, .unit = "m",
     .range = keys::kPositive, .required = true},
    {.name = "diameter", .member = &StructureSpec::diameter, .unit = "m",
     .range = keys::kPositive},
    {.name = "butt_diameter", .member = &StructureSpec::butt_diameter, .unit = "m",
     .range = keys::kPositive},
    {.name = "top_diameter", .member = &StructureSpec::top_diameter, .unit = "m",
     .range = keys::kPositive},
    {.name = "segment_length", .member = &StructureSpec::segment_length, .unit = "m",
     .range = keys::kPositive},
    {.name = "spacing", .member = &StructureSpec::spacing, .unit = "m", .range = keys::kPositive},
    {.name = "angle", .member = &StructureSpec::angle, .unit = "deg",
     .range = keys::kAngleToContour},
    {.name = "stumps_per_log", .member = &StructureSpec::stumps_per_log,
     .range = keys::kStumpCount},
    {.name = "stump_diameter", .member = &StructureSpec::stump_diameter, .unit = "m",
     .range = keys::kPositive},
    {.name = "stump_height", .member = &StructureSpec::stump_height, .unit = "m",
     .range = keys::kPositive},
    {.name = "attachment_stiffness", .member = &StructureSpec::attachment_stiffness,
     .unit = "N/m", .range = keys::kPositive},
    {.name = "attachment_breaking_force", .member = &StructureSpec::attachment_breaking_force,
     .unit = "N", .range = keys::kPositive},
});

// [output]; and by hand: vtk_format, probe, probes, bond_history.
inline constexpr auto kOutputKeys = std::to_array<KeyRow<OutputSpec>>({
    {.name = "history_interval", .member = &OutputSpec::history_interval, .unit = "s",
     .range = keys::kPositive},
    {.name = "checkpoint_interval", .member = &OutputSpec::checkpoint_interval, .unit = "s",
     .range = keys::kPositive},
    {.name = "vtk_interval", .member = &OutputSpec::vtk_interval, .unit = "s",
     .range = keys::kPositive},
    {.name = "bond_history_interval", .member = &OutputSpec::bond_history_interval, .unit = "s",
     .range = keys::kPositive},
});

// [output] probe; and by hand: body, or the node selector.
inline constexpr auto kProbeKeys = std::to_array<KeyRow<ProbeSpec>>({
    {.name = "direction", .member = &ProbeSpec::direction, .nonzero = true},
});

// [verdict]; and by hand: downhill_direction, line_point ([x, y]), domain ([xmin, xmax, ymin, ymax]).
inline constexpr auto kVerdictKeys = std::to_array<KeyRow<VerdictSpec>>({
    {.name = "stop_speed", .member = &VerdictSpec::stop_speed, .unit = "m/s",
     .range = keys::kPositive},
    {.name = "stop_time", .member = &VerdictSpec::stop_time, .unit = "s",
     .range = keys::kPositive},
    {.name = "line_offset", .member = &VerdictSpec::line_offset, .unit = "m"},
});

}  // namespace stemdem
