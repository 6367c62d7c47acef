#pragma once
// The rules of a scenario that span several keys or entries, each checked once, here: which of
// two alternative keys is given (end or direction and length, mass or density, ...), the keys a
// shape or law needs, relations between values (elastic limit below the modulus of rupture,
// alpha_unld above alpha_nl, unloading stiffness above loading stiffness, a plane cannot be
// free, an anchor's failure rotation beyond its yield rotation, a cable's other end), and names
// that refer to other entries (a stem's material, unique names, the probe's body, the materials
// of a contact law).
//
// compile() calls check_scenario_rules() before anything else, so that the rules hold for a
// scenario read from a file and for one built in code alike. The parser checks each key on its
// own (type, range, required) and does not repeat these. The rules that need the compiled model
// are compile()'s, with the helpers below: a node selector against the stem's nodes (and its
// stem by name), a degree of freedom driven twice, the segment count that segment_length gives,
// the time step against the stability limit.
//
// Every message names the file, line, column and dotted key of the item at fault: the key's own
// location when the parser recorded it (KeyLocations), else the item's.
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "scenario/spec.hpp"

namespace stemdem {

// Throws InputError at the first broken rule.
void check_scenario_rules(const ScenarioSpec& spec);

namespace rules {

// Where a message about `key` of an item points: where the key was written, else the item.
inline const SourceLocation& where_of(const SourceLocation& item, const KeyLocations& keys,
                                      std::string_view key) {
  const SourceLocation* where = keys.find(key);
  return where != nullptr ? *where : item;
}

// path: the item's dotted path ("stems[0]"); the message is about path.key.
[[noreturn]] void fail(const SourceLocation& where, const std::string& path, std::string_view key,
                       const std::string& message);

// A key as a message shows it: its value as written, and where it was written (or nullptr).
struct Shown {
  std::string_view key;
  std::string value;
  const SourceLocation* where;
};

// Two keys of an item that exclude each other are both given: the one further down the file is
// at fault ("got both a = 1 and b = 2, expected only one of them: <hint>").
[[noreturn]] void fail_both(const SourceLocation& item, const std::string& path, const Shown& a,
                            const Shown& b, std::string_view hint);

// A name that is not among the defined ones ("unknown stem "x"; did you mean "y"?").
[[noreturn]] void fail_unknown(const SourceLocation& where, const std::string& path,
                               std::string_view key, std::string_view kind,
                               const std::string& name, const std::vector<std::string>& defined);

}  // namespace rules
}  // namespace stemdem
