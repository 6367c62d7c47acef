// Key paths into a scenario document (campaign/overrides.hpp).
#include "campaign/overrides.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/format.hpp"
#include "core/names.hpp"

namespace stemdem {
namespace {

struct Segment {
  std::string key;             // may be empty after an array entry: "[2]"
  std::optional<std::size_t> index;
};

// "a.b[2].c" -> {a}, {b, 2}, {c}; nullopt for a malformed path.
std::optional<std::vector<Segment>> split_path(std::string_view path) {
  std::vector<Segment> out;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    std::string_view part = path.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start);
    Segment s;
    const std::size_t bracket = part.find('[');
    s.key = std::string(part.substr(0, bracket));
    if (bracket != std::string_view::npos) {
      if (part.back() != ']' || part.size() < bracket + 3) return std::nullopt;
      const auto digits = part.substr(bracket + 1, part.size() - bracket - 2);
      std::size_t i = 0;
      for (const char ch : digits) {
        if (ch < '0' || ch > '9' || i > 100000000) return std::nullopt;
        i = i * 10 + static_cast<std::size_t>(ch - '0');
      }
      s.index = i;
    }
    if (s.key.empty()) return std::nullopt;
    out.push_back(std::move(s));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return out;
}

std::string keys_of(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "'" : ", '") + k + "'";
  return out.empty() ? "none" : out;
}

bool is_number(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }

bool is_vector(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (a == nullptr || a->empty()) return false;
  for (const auto& e : *a)
    if (!is_number(e)) return false;
  return true;
}

// The names of the entries of an array of tables (for the message when none matches).
std::vector<std::string> entry_names(const toml::array& a) {
  std::vector<std::string> names;
  for (const auto& e : a)
    if (const toml::table* t = e.as_table())
      if (const auto name = (*t)["name"].value<std::string>()) names.push_back(*name);
  return names;
}

// Where a path leads: the node, with the table holding the last key (for kinetic_energy).
struct Walk {
  const toml::node* node = nullptr;
  const toml::table* parent = nullptr;  // the table of the last key
  std::string last_key;
  bool component = false;  // the node is an element of a vector
  std::size_t index = 0;   // the element's index (component)
};

// Walks the path; a failure sets *why.
std::optional<Walk> walk(const toml::table& document, const std::vector<Segment>& segments,
                         std::string* why) {
  const toml::node* node = &document;
  Walk w;
  std::string at;  // the path walked so far
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const toml::table* table = node->as_table();
    if (table == nullptr) {
      const toml::array* entries = node->as_array();
      if (entries != nullptr && !entries->empty() && entries->front().is_table()) {
        // After an array of tables, the segment is an entry's name.
        const toml::table* found = nullptr;
        for (const auto& e : *entries)
          if (const toml::table* t = e.as_table())
            if ((*t)["name"].value<std::string>() == s.key) found = t;
        if (found == nullptr) {
          const auto names = entry_names(*entries);
          const auto near = nearest_name(s.key, names);
          *why = fmt::format("'{}' has no entry named '{}'{}", shortened(at), shortened(s.key),
                             !near.empty() ? fmt::format(" (did you mean '{}'?)", near)
                                  : fmt::format(" (its entries: {})", fmt::join(names, ", ")));
          return std::nullopt;
        }
        at += "." + s.key;
        if (s.index) {
          *why = fmt::format("'{}[{}]': an entry of '{}' is a table, not an array", shortened(at), *s.index, shortened(at));
          return std::nullopt;
        }
        node = found;
        continue;
      }
      *why = fmt::format("'{}' is a value, not a table: nothing is under it", shortened(at));
      return std::nullopt;
    }
    const toml::node* child = table->get(s.key);
    if (child == nullptr) {
      if (s.key == "kinetic_energy" && !s.index && i + 1 == segments.size() && table->get("velocity") &&
          is_vector(*table->get("velocity"))) {
        w.node = nullptr;
        w.parent = table;
        w.last_key = s.key;
        return w;
      }
      std::vector<std::string> keys;
      for (const auto& [k, v] : *table) keys.emplace_back(k.str());
      const auto near = nearest_name(s.key, keys);
      *why = fmt::format("{} has no key '{}' ({})", at.empty() ? "the scenario" : "'" + shortened(at) + "'", shortened(s.key),
                         !near.empty() ? fmt::format("did you mean '{}'?", near)
                              : "its keys: " + keys_of(keys));
      return std::nullopt;
    }
    at += (at.empty() ? "" : ".") + s.key;
    w.parent = table;
    w.last_key = s.key;
    node = child;
    if (s.index) {
      const toml::array* a = child->as_array();
      if (a == nullptr) {
        *why = fmt::format("'{}' is not an array: it has no element [{}]", shortened(at), *s.index);
        return std::nullopt;
      }
      if (*s.index >= a->size()) {
        *why = fmt::format("'{}' has {} element(s): [{}] is past its end", shortened(at), a->size(), *s.index);
        return std::nullopt;
      }
      node = a->get(*s.index);
      at += fmt::format("[{}]", *s.index);
      w.component = !node->is_table();
      w.index = *s.index;
    }
  }
  w.node = node;
  return w;
}

}  // namespace

std::optional<KeyTarget> locate_key(const toml::table& document, std::string_view path,
                                    std::string* why) {
  const auto segments = split_path(path);
  if (!segments) {
    *why = fmt::format("'{}' is not a key path (keys joined by '.', an index as [i])", shortened(path));
    return std::nullopt;
  }
  const auto w = walk(document, *segments, why);
  if (!w) return std::nullopt;
  KeyTarget target;
  if (w->node == nullptr) {  // the derived kinetic_energy
    target.kind = KeyKind::KineticEnergy;
    const auto name = (*w->parent)["name"].value<std::string>();
    if (!name) {
      *why = "kinetic_energy belongs to a [[bodies]] entry with a name and a velocity";
      return std::nullopt;
    }
    target.body = *name;
    const std::string p(path);
    target.velocity_path = p.substr(0, p.size() - std::string_view("kinetic_energy").size()) + "velocity";
    return target;
  }
  const toml::node& n = *w->node;
  target.integer = n.is_integer();
  if (n.is_integer()) {
    target.kind = w->component ? KeyKind::Component : KeyKind::Integer;
  } else if (n.is_floating_point()) {
    target.kind = w->component ? KeyKind::Component : KeyKind::Number;
  } else if (n.is_string()) {
    target.kind = KeyKind::Word;
  } else if (is_vector(n)) {
    target.kind = KeyKind::Vector;
  } else {
    *why = fmt::format("'{}' is {}, not a number, a word or a vector of numbers", shortened(path),
                       n.is_table() ? "a table" : n.is_array() ? "an array that is not a vector of numbers"
                                                               : "a boolean or a date");
    return std::nullopt;
  }
  return target;
}

void set_key(toml::table& document, std::string_view path, const CampaignValue& value, bool as_float) {
  std::string why;
  const auto segments = split_path(path);
  const auto w = segments ? walk(document, *segments, &why) : std::nullopt;
  if (!w || w->node == nullptr) throw std::invalid_argument("cannot set '" + std::string(path) + "': " + why);
  // walk gives const nodes of the caller's mutable document.
  toml::node& n = const_cast<toml::node&>(*w->node);
  if (const auto* word = std::get_if<std::string>(&value)) {
    if (!n.is_string())
      throw std::invalid_argument(fmt::format("'{}' takes a number, got the word \"{}\"", shortened(path), shortened(*word)));
    *n.as_string() = *word;
    return;
  }
  const double x = std::get<double>(value);
  if (n.is_string())
    throw std::invalid_argument(fmt::format("'{}' takes a word, got the number {}", shortened(path), format_number(x)));
  if (n.is_integer() && !as_float && std::nearbyint(x) == x && std::abs(x) <= 9.0e15) {
    *n.as_integer() = static_cast<std::int64_t>(x);
    return;
  }
  if (n.is_integer()) {
    // An integer in the file may be a number the user wrote without a point (position = [0, 8,
    // 0]): it becomes a float, and the scenario's parser says whether the key takes one.
    auto& parent = const_cast<toml::table&>(*w->parent);
    if (w->component)
      parent.get(w->last_key)->as_array()->replace(parent.get(w->last_key)->as_array()->cbegin() +
                                                       static_cast<std::ptrdiff_t>(w->index), x);
    else
      parent.insert_or_assign(w->last_key, x);
    return;
  }
  if (n.is_floating_point()) {
    *n.as_floating_point() = x;
    return;
  }
  toml::array& a = *n.as_array();
  double length2 = 0.0;
  for (const auto& e : a) length2 += std::pow(e.value<double>().value_or(0.0), 2);
  if (!(length2 > 0.0))
    throw std::invalid_argument(fmt::format(
        "'{}' is a zero vector in the base scenario: a length {} along it has no direction", path,
        format_number(x)));
  const double scale = x / std::sqrt(length2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double c = a.get(i)->value<double>().value_or(0.0) * scale;
    a.replace(a.cbegin() + static_cast<std::ptrdiff_t>(i), c);
  }
}

const toml::node* node_at(const toml::table& document, std::string_view path, std::string* why) {
  const auto segments = split_path(path);
  if (!segments) {
    *why = fmt::format("'{}' is not a key path (keys joined by '.', an index as [i])", shortened(path));
    return nullptr;
  }
  const auto w = walk(document, *segments, why);
  if (w && w->node == nullptr) *why = fmt::format("'{}' is not a key of the scenario", shortened(path));
  return w ? w->node : nullptr;
}

bool put_node(toml::table& document, std::string_view path, const toml::node& value, std::string* why) {
  auto segments = split_path(path);
  if (!segments) {
    *why = fmt::format("'{}' is not a key path (keys joined by '.', an index as [i])", shortened(path));
    return false;
  }
  Segment last = segments->back();
  segments->pop_back();
  // walk gives const nodes of the caller's mutable document.
  const toml::node* holder = &document;
  if (!segments->empty()) {
    const auto w = walk(document, *segments, why);
    if (!w) return false;
    holder = w->node;
  }
  auto* table = const_cast<toml::table*>(holder != nullptr ? holder->as_table() : nullptr);
  if (table == nullptr) {
    *why = fmt::format("'{}' is not under a table", shortened(path));
    return false;
  }
  if (!last.index) {
    value.visit([&](const auto& v) { table->insert_or_assign(last.key, v); });
    return true;
  }
  auto* array = table->get(last.key) != nullptr ? table->get(last.key)->as_array() : nullptr;
  if (array == nullptr || *last.index >= array->size()) {
    *why = array == nullptr ? fmt::format("'{}' is not an array: it has no element [{}]", shortened(last.key), *last.index)
                            : fmt::format("'{}' has {} element(s): [{}] is past its end", shortened(last.key),
                                          array->size(), *last.index);
    return false;
  }
  value.visit([&](const auto& v) {
    array->replace(array->cbegin() + static_cast<std::ptrdiff_t>(*last.index), v);
  });
  return true;
}

std::optional<double> number_at(const toml::table& document, std::string_view path) {
  std::string why;
  const auto segments = split_path(path);
  const auto w = segments ? walk(document, *segments, &why) : std::nullopt;
  if (!w || w->node == nullptr) return std::nullopt;
  return w->node->value<double>();
}

}  // namespace stemdem
