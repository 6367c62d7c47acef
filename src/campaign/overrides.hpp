#pragma once
// Putting a sample's values into the base scenario's document by key path (docs/campaigns.md,
// "Paths"). A path is keys joined by '.': a table's key; after an array of tables, the entry's
// `name` ("bodies.rock") or its index ("stems[0]"); a vector's component by index
// ("bodies.rock.position[2]"). A number given to a whole vector sets its length along the base
// vector's direction (a speed along the given velocity). The derived key "kinetic_energy" of a
// body (one with a velocity) is not a scenario key: campaign/prepare.cpp turns it into the length
// of the velocity, from the body's compiled mass.
#include <optional>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "campaign/spec.hpp"
#include "core/types.hpp"

namespace stemdem {

enum class KeyKind { Number, Integer, Word, Vector, Component, KineticEnergy };

struct KeyTarget {
  KeyKind kind = KeyKind::Number;
  bool integer = false;  // the base value is written as an integer (a key or a vector's component)
  std::string body;  // KineticEnergy: the body's name (its table holds `name` and `velocity`)
  std::string velocity_path;  // KineticEnergy: the path of its velocity
};

// What the path names in the document; nullopt and *why set to the reason (the key that is
// missing, with the keys there are) when it names nothing that can be varied.
std::optional<KeyTarget> locate_key(const toml::table& document, std::string_view path,
                                    std::string* why);

// Sets the value at path (which locate_key accepted). Throws std::invalid_argument with the
// reason when the value does not fit the key (a word for a number, a length for a zero vector).
// An integer in the document stays one when the value is whole (and as_float is false), else
// becomes a float: whether the key takes it is the scenario parser's to say. Not for
// KineticEnergy keys.
void set_key(toml::table& document, std::string_view path, const CampaignValue& value,
             bool as_float = false);

// The node at path, whatever it is (a value, a vector, a table, an entry of an array of
// tables); null and *why set to the reason when the path names nothing.
const toml::node* node_at(const toml::table& document, std::string_view path, std::string* why);

// Puts a copy of `value` at path: it replaces the node there, or adds the key to the table that
// the rest of the path names (the Python API's `scenario[path] = value`). False and *why set when
// the path's table (or array) is not there. Whether the scenario takes the key is the parser's
// to say.
bool put_node(toml::table& document, std::string_view path, const toml::node& value, std::string* why);

// The number at path (a number key or a component), nullopt for anything else.
std::optional<double> number_at(const toml::table& document, std::string_view path);

}  // namespace stemdem
