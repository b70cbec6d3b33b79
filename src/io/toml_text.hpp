// TOML text to a toml++ document, behind a guard for the parser's undefined behaviour. Every
// TOML file legsync reads (scenarios, sweep specs, a sweep's fixed values) goes through
// parse_toml_text. Internal: toml++ is a private dependency of legsync, so this header is not
// installed.
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <stdexcept>
#include <string_view>

namespace legsync {

/// A syntax error in TOML text; what() is "source:line:column: not valid TOML: ...". The
/// readers rethrow it as their own error type (ScenarioError, SweepSpecError).
class TomlSyntaxError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The document of `text`, named `source` in messages. Before toml++ 3.3 (Debian 12's) sees
/// the text, refuses the non-ASCII characters that would reach its undefined behaviour (see
/// toml_text.cpp): TOML allows them in none of those places, except text that starts right
/// after a multi-line string's line-ending backslash, which is refused too.
[[nodiscard]] toml::table parse_toml_text(std::string_view text, std::string_view source);

/// The value of a TOML number, integer or float alike (`15` is 15.0, as every legsync file
/// reads numbers); nullopt for a node of any other type. May be non-finite (`nan`, `inf`):
/// the readers refuse those with their own key.
[[nodiscard]] inline std::optional<double> toml_number(const toml::node& node) {
  if (const auto* integer = node.as_integer()) return static_cast<double>(integer->get());
  if (const auto* floating = node.as_floating_point()) return floating->get();
  return std::nullopt;
}

}  // namespace legsync
