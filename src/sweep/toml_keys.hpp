// Dotted scenario keys ("slave.leg.me", "slave.controller.k[0]") on a toml++ document: find
// the node a key names, and set it. A key is set, never created: one the document does not
// have is refused naming the first part that is missing. Internal to the library.
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "io/scenario_document.hpp"  // toml_type_name

namespace legsync::sweep_detail {

/// A key the document does not have, or that is malformed; what() says which part and why.
class KeyError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// One step of a key: a table key, or an array index.
struct KeyStep {
  std::string name;       ///< the table key; empty for an index
  std::size_t index = 0;  ///< the array index, when name is empty
};

/// "a.b[0].c" -> a, b, [0], c. Bare keys (A-Z a-z 0-9 _ -) and decimal indices; KeyError otherwise.
[[nodiscard]] std::vector<KeyStep> parse_key(std::string_view key);

/// The node `key` names. KeyError naming the missing part ("no key `mee` in [slave.leg] (it
/// has: ...)"), the index out of range, or the part that is not a table or not an array.
[[nodiscard]] toml::node& find_node(toml::table& document, std::string_view key);

/// Sets the number at `key` (which must exist): an integer stays an integer when `value` is a
/// whole number it can hold; otherwise the node becomes a float.
void set_number(toml::table& document, std::string_view key, double value);

/// Replaces the node at `key` (which must exist) by `value` (any TOML value).
void set_node(toml::table& document, std::string_view key, const toml::node& value);

}  // namespace legsync::sweep_detail
