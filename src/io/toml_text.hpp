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

/// The document of `text`, named `source` in messages. toml++ 3.3 (Debian 12's) has undefined
/// behaviour on some non-ASCII characters wherever it tests for whitespace (toml_text.cpp), so:
/// first a guard refuses a non-ASCII character where TOML allows none, with its line and
/// column (and right after a multi-line string's line-ending backslash, where TOML allows one);
/// then every character with the undefined test is replaced by a private-use stand-in for the
/// parse, and put back in the document's strings and keys and in toml++'s messages. A stand-in
/// in the text itself (U+F0000 on, see the message) is refused.
[[nodiscard]] toml::table parse_toml_text(std::string_view text, std::string_view source);

/// Whether toml++ 3.3's test for non-ASCII whitespace is undefined for `c` (the characters
/// parse_toml_text gives it stand-ins for); fuzz/toml_guard_sweep.cpp checks, under the
/// sanitizers, that it is defined for every other one.
[[nodiscard]] bool toml_whitespace_test_is_undefined(char32_t c) noexcept;

/// The value of a TOML number, integer or float alike (`15` is 15.0, as every legsync file
/// reads numbers); nullopt for a node of any other type. May be non-finite (`nan`, `inf`):
/// the readers refuse those with their own key.
[[nodiscard]] inline std::optional<double> toml_number(const toml::node& node) {
  if (const auto* integer = node.as_integer()) return static_cast<double>(integer->get());
  if (const auto* floating = node.as_floating_point()) return floating->get();
  return std::nullopt;
}

}  // namespace legsync
