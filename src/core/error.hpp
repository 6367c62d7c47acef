#pragma once
// Errors of stemdem. InputError is bad user input (exit code 2); SimulationError is a run that
// went wrong (exit code 1), such as an instability.
#include <stdexcept>
#include <string>

namespace stemdem {

// Where in a user file a value came from. line/column are 1-based, 0 when unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

class InputError : public std::runtime_error {
 public:
  // key: the dotted path of the offending key (for example "stems[0].diameter"); may be empty.
  InputError(SourceLocation where, std::string key, const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& key() const { return key_; }

 private:
  SourceLocation where_;
  std::string key_;
};

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "file:line:column: " (the parts that are known), for messages.
std::string format_location(const SourceLocation& where);

}  // namespace stemdem
