#pragma once
// The contacts of a state: the active contacts (sorted by key, with what each carries from step to
// step) and the sweep order of the broad phase (ContactSet, in State), and the scratch arrays of
// contact detection (ContactScratch, in StepWorkspace), kept so that a step allocates nothing once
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

// The contacts that continue from step to step (part of State).
struct ContactSet {
  std::vector<Contact> active;      // sorted by key
  // Sorted by lower.x by an insertion sort that starts from the order of the step before. Kept in
  // the State for that order: colliders whose boxes start at the same x stay in the order they
  // had, and the order of the candidates is the order in which contact forces are summed on a
  // node, so a fresh sort could change the last bits of a resumed run. (The bounds themselves are
  // recomputed every step.)
  std::vector<ColliderBox> boxes;
};

// Where two colliders touch (contact.cpp's narrow phase, planes and terrain).
struct ContactTouch {
  double overlap = 0.0;          // [m]
  Vec3 normal = Vec3::UnitZ();   // from b to a
  Vec3 point = Vec3::Zero();     // [m]
  double t_a = 0.0, t_b = 0.0;   // axis parameters
  double r_eff = 0.0;            // [m]
};

// A touch the narrow phase found, resolved once it is known which contacts continue.
struct PendingTouch {
  ColliderId a = 0, b = 0;
  ContactTouch touch;
  std::int32_t law = -1;
  std::uint64_t key = 0;
};

// Scratch of contact detection (part of StepWorkspace): written by every step before it is read.
struct ContactScratch {
  std::vector<Contact> next;        // built during detection, swapped with ContactSet::active
  std::vector<std::uint64_t> candidates;   // pairs of the broad phase
  std::vector<PendingTouch> pending;       // the candidates that touch
  std::vector<std::uint8_t> node_is_free;  // stem node with no live bond: a collider of its own
  std::vector<std::uint64_t> inherited;    // keys of ended contacts whose memory went on
  double stored = 0.0;  // [J] running sum of the elastic energy of the contacts found this step
};

}  // namespace stemdem
