// Deterministic companion of scenario_reader_fuzzer (scripts/fuzz.sh runs it first). toml++
// 3.3's whitespace test is undefined for some non-ASCII characters (src/io/toml_text.cpp), and
// parse_toml_text, which every TOML file legsync reads goes through, guards against it twice:
// a guard that refuses them where TOML allows none, and stand-ins for all of them during the
// parse. This checks both, under the fuzz build's sanitizers (which abort on the first report):
// - the stand-ins' ranges are complete: toml++'s test, called on every other code point, is
//   defined (and finds the 20 whitespace characters it lists);
// - into each seed file it inserts, at every byte position, each of the troublesome characters
//   (one from each range, alone, after a backslash, and inside values that start with a digit
//   or a sign) and parses the result. libFuzzer found such contexts one at a time: after a
//   value, in a table header, after a line-ending backslash, after an escape's backslash,
//   inside a number, after a quoted key part. (What the reader does after parsing is the
//   fuzzer's part; leaving it out keeps the sweep to seconds.)
//
// A bug is a sanitizer report, a crash, or an exception other than TomlSyntaxError.
// Usage: toml_guard_sweep SEED.toml...
#include <cstdio>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "io/toml_text.hpp"

#if defined(__has_include)
#if __has_include(<sanitizer/common_interface_defs.h>)
#include <sanitizer/common_interface_defs.h>
#define LEGSYNC_HAVE_DEATH_CALLBACK 1
#endif
#endif

namespace {

// The input being read, for the message when a sanitizer ends the process.
const char* current_seed = "";
std::size_t current_at = 0;
std::string current_text;

void say_input() {
  std::fprintf(stderr,
               "toml_guard_sweep: the report came while checking %s, at %zu (a byte or a code point)\n",
               current_seed, current_at);
  if (std::FILE* out = std::fopen("toml_guard_sweep-finding.toml", "wb")) {
    std::fwrite(current_text.data(), 1, current_text.size(), out);
    std::fclose(out);
    std::fprintf(stderr, "toml_guard_sweep: the input is in toml_guard_sweep-finding.toml\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: toml_guard_sweep SEED.toml...\n");
    return 2;
  }
  // U+00A7, U+3001 and U+FEF7 (the three ranges), U+00A0 (whitespace to toml++, not to TOML),
  // the backslash contexts of multi-line basic strings, and quotes inside a value that starts
  // with a digit or a sign (which toml++ reads ahead to its end).
  const std::string_view insertions[] = {
      "\xc2\xa7",        "\xe3\x80\x81",        "\xef\xbb\xb7",      "\xc2\xa0",
      "\\\xc2\xa7",      "\\ \xef\xbb\xb7",     "\\\n \xe3\x80\x81", "1\"\xc2\xa7\"",
      "+'\xef\xbb\xbd'", "1[\"\xe3\x80\x81\"]", "1.\"\xc2\xa7\""};
#ifdef LEGSYNC_HAVE_DEATH_CALLBACK
  __sanitizer_set_death_callback(say_input);
#endif
  // The stand-ins' ranges are complete: toml++'s test is defined for every other character
  // (a sanitizer ends the process here otherwise). The fuzz build has toml++ header-only.
  current_seed = "toml::impl::is_non_ascii_horizontal_whitespace on every code point outside the ranges";
  long defined = 0;
  for (char32_t c = 0x80; c <= 0x10FFFF; ++c) {
    if (legsync::toml_whitespace_test_is_undefined(c)) continue;
    current_at = c;
    if (toml::impl::is_non_ascii_horizontal_whitespace(c)) ++defined;
  }
  if (defined != 20) {
    std::fprintf(stderr, "toml_guard_sweep: %ld non-ASCII whitespace characters, expected 20\n", defined);
    return 1;
  }
  long accepted = 0, refused = 0;
  for (int arg = 1; arg < argc; ++arg) {
    std::ifstream in(argv[arg], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "toml_guard_sweep: cannot read %s\n", argv[arg]);
      return 2;
    }
    const std::string seed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (std::size_t at = 0; at <= seed.size(); ++at) {
      for (std::string_view insertion : insertions) {
        current_seed = argv[arg];
        current_at = at;
        current_text = seed;
        current_text.insert(at, insertion);
        try {
          (void)legsync::parse_toml_text(current_text, "sweep.toml");
          ++accepted;
        } catch (const legsync::TomlSyntaxError&) {
          ++refused;
        } catch (const std::exception& error) {
          std::fprintf(stderr, "toml_guard_sweep: %s, insertion at byte %zu: not a TomlSyntaxError: %s\n",
                       argv[arg], at, error.what());
          return 1;
        }
      }
    }
  }
  std::printf("toml_guard_sweep: %d seed(s), %ld inputs accepted, %ld refused, no findings\n", argc - 1,
              accepted, refused);
  return 0;
}
