#pragma once
// The contacts of a state: the active contacts (sorted by key, with what each carries from step to
// step) and the scratch arrays of contact detection, kept so that a step allocates nothing once
// their capacity has grown.
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "physics/contact_law.hpp"

namespace stemdem {

// Colliders are numbered: stem segments (bond index) [0, B), stem nodes B + node, bodies
// B + N + body. A contact key is (lower id << 32) | higher id.
using ColliderId = std::uint32_t;

struct Contact {
  std::uint64_t key = 0;
  ColliderId a = 0, b = 0;        // the normal points from b to a
  ContactMemory memory;
  Vec3 point = Vec3::Zero();      // [m] contact point (midway in the overlap)
  Vec3 normal = Vec3::UnitZ();
  Vec3 force = Vec3::Zero();      // [N] on a
  double overlap = 0.0;           // [m]
  double stored = 0.0;            // [J]
};

struct ColliderBox {
  ColliderId id = 0;
  Vec3 lower = Vec3::Zero(), upper = Vec3::Zero();
};

struct ContactSet {
  std::vector<Contact> active;      // sorted by key
  std::vector<Contact> next;        // built during detection, swapped with active
  std::vector<ColliderBox> boxes;   // sorted by lower.x (insertion sort: nearly sorted each step)
  std::vector<std::uint64_t> candidates;
  std::vector<std::uint8_t> node_is_free;  // stem node with no live bond: a collider of its own
};

}  // namespace stemdem
