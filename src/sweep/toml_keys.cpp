#include "sweep/toml_keys.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace legsync::sweep_detail {
namespace {

bool is_bare_key_character(char c) noexcept {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

/// The dotted text of the first `count` steps, for messages: "slave.controller.k[0]".
std::string prefix(const std::vector<KeyStep>& steps, std::size_t count) {
  std::string text;
  for (std::size_t i = 0; i < count; ++i) {
    if (steps[i].name.empty()) {
      // Appended piece by piece: GCC 12's -Wrestrict misfires on "[" + std::string.
      text += '[';
      text += std::to_string(steps[i].index);
      text += ']';
    } else {
      if (!text.empty()) text += '.';
      text += steps[i].name;
    }
  }
  return text;
}

/// The keys of a table, for a message: "m1, l1, ...".
std::string key_list(const toml::table& table) {
  std::string list;
  for (const auto& [name, node] : table) list += (list.empty() ? "" : ", ") + std::string(name.str());
  return list.empty() ? "nothing" : list;
}

struct Location {
  toml::node* parent = nullptr;  // a table or an array
  KeyStep last;
};

/// The parent of the node `key` names and the step from it, checking every step exists.
Location locate(toml::table& document, const std::vector<KeyStep>& steps) {
  toml::node* node = &document;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const KeyStep& step = steps[i];
    const std::string where = prefix(steps, i);
    toml::node* child = nullptr;
    if (!step.name.empty()) {
      toml::table* table = node->as_table();
      if (table == nullptr) {
        throw KeyError(where + " is " + toml_type_name(*node) +
                       " in the base scenario, not a table, so it has no key `" + step.name + "`");
      }
      child = table->get(step.name);
      if (child == nullptr) {
        throw KeyError("no key `" + step.name + "` " +
                       (where.empty() ? std::string("at the top level") : "in [" + where + "]") +
                       " of the base scenario (it has: " + key_list(*table) +
                       "); a sweep sets keys of the base scenario, it does not create them");
      }
    } else {
      toml::array* array = node->as_array();
      if (array == nullptr) {
        throw KeyError(where + " is " + toml_type_name(*node) +
                       " in the base scenario, not an array, so it has no [" + std::to_string(step.index) +
                       "]");
      }
      if (step.index >= array->size()) {
        throw KeyError("index " + std::to_string(step.index) + " is out of range: " + where + " has " +
                       std::to_string(array->size()) + " elements in the base scenario (indices start at 0)");
      }
      child = array->get(step.index);
    }
    if (i + 1 == steps.size()) return {node, step};
    node = child;
  }
  throw KeyError("an empty key");
}

void replace(const Location& location, const toml::node& value) {
  value.visit([&](const auto& concrete) {
    if (location.last.name.empty()) {
      toml::array& array = *location.parent->as_array();
      array.replace(array.cbegin() + static_cast<std::ptrdiff_t>(location.last.index), concrete);
    } else {
      location.parent->as_table()->insert_or_assign(location.last.name, concrete);
    }
  });
}

toml::node& child_of(const Location& location) {
  if (location.last.name.empty()) return *location.parent->as_array()->get(location.last.index);
  return *location.parent->as_table()->get(location.last.name);
}

}  // namespace

std::vector<KeyStep> parse_key(std::string_view key) {
  if (key.empty()) throw KeyError("an empty key");
  std::vector<KeyStep> steps;
  std::size_t at = 0;
  const auto malformed = [&](const std::string& why) -> KeyError {
    return KeyError("\"" + std::string(key) +
                    "\" is not a dotted scenario key like slave.leg.me or "
                    "slave.controller.k[0]: " +
                    why);
  };
  bool expect_name = true;
  while (at < key.size()) {
    if (key[at] == '[') {
      if (steps.empty()) throw malformed("it starts with an index");
      const std::size_t close = key.find(']', at);
      if (close == std::string_view::npos) throw malformed("an unclosed [");
      const std::string_view digits = key.substr(at + 1, close - at - 1);
      if (digits.empty() || digits.size() > 9) throw malformed("an index must be 0 to 999999999");
      std::size_t index = 0;
      for (char c : digits) {
        if (c < '0' || c > '9')
          throw malformed("an index must be a whole number, got [" + std::string(digits) + "]");
        index = index * 10 + static_cast<std::size_t>(c - '0');
      }
      steps.push_back({"", index});
      at = close + 1;
      expect_name = false;
    } else if (key[at] == '.') {
      if (expect_name) throw malformed("an empty part");
      ++at;
      expect_name = true;
    } else {
      if (!expect_name) throw malformed("a part must follow a dot");
      const std::size_t begin = at;
      while (at < key.size() && is_bare_key_character(key[at])) ++at;
      if (at == begin) throw malformed("unexpected character '" + std::string(1, key[at]) + "'");
      steps.push_back({std::string(key.substr(begin, at - begin)), 0});
      expect_name = false;
    }
  }
  if (expect_name) throw malformed("it ends with a dot");
  return steps;
}

toml::node& find_node(toml::table& document, std::string_view key) {
  return child_of(locate(document, parse_key(key)));
}

void set_number(toml::table& document, std::string_view key, double value) {
  const Location location = locate(document, parse_key(key));
  toml::node& node = child_of(location);
  // 2^63 is exact in a double; every whole double below it in magnitude fits an int64_t.
  constexpr double kInt64Limit = 9223372036854775808.0;
  if (auto* integer = node.as_integer(); integer != nullptr && std::isfinite(value) &&
                                         std::trunc(value) == value && std::abs(value) < kInt64Limit) {
    *integer = static_cast<std::int64_t>(value);
  } else if (auto* floating = node.as_floating_point(); floating != nullptr) {
    *floating = value;
  } else {
    replace(location, toml::value<double>(value));
  }
}

void set_node(toml::table& document, std::string_view key, const toml::node& value) {
  replace(locate(document, parse_key(key)), value);
}

}  // namespace legsync::sweep_detail
