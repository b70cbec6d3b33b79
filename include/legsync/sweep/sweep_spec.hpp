// A sweep's spec file (TOML, docs/sweeps.md): a base scenario, settings fixed for every case,
// and a design (a grid, or a Latin hypercube) over parameters named by their dotted scenario
// keys. Reading a spec checks everything a case does not decide, so that a bad spec is
// refused, naming its key, before any case runs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace legsync {

/// A bad sweep spec: names the spec key at fault (e.g. "parameters[1].count") and what was
/// expected; for a parameter or fixed key the base scenario does not have, the scenario key too.
class SweepSpecError : public std::invalid_argument {
 public:
  SweepSpecError(std::string key, const std::string& message)
      : std::invalid_argument(key.empty() ? message : key + ": " + message), key_(std::move(key)) {}
  /// The spec key at fault, "" for the file as a whole.
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

enum class SweepDesign {
  grid,             ///< every combination of each parameter's values
  latin_hypercube,  ///< N seeded samples, each parameter's N equal strata each hit once
};

/// How values are spread between two ends.
enum class Spacing {
  linear,       ///< equal differences
  logarithmic,  ///< equal ratios (both ends > 0)
};

/// The sync time a sweep's figures show (the table has both joints).
enum class SyncTimeMeasure {
  joint1,  ///< the slave's joint 1 (hip)
  joint2,  ///< the slave's joint 2 (knee)
  max,     ///< the later of the two: the slave is synchronized when both joints are
};

/// One swept parameter: a number of the base scenario, addressed by its dotted key.
struct SweepParameter {
  /// The scenario key, e.g. "slave.leg.me", "slave.controller.boundary_layer",
  /// "slave.controller.k[0]" (an array element, 0-based). Units: the key's (docs/scenario.md).
  std::string key;
  /// Its value in the base scenario (with the spec's fixed settings).
  double base_value = 0.0;
  /// grid: the values, in order, as given (`values`) or spread (`start`/`stop`/`count`,
  /// `relative`/`count`).
  std::vector<double> values;
  /// latin-hypercube: the range sampled, min < max (`min`/`max`, or base_value (1 -+ relative)).
  double min = 0.0, max = 0.0;
  /// How grid values from start/stop, and latin-hypercube samples, are spread.
  Spacing spacing = Spacing::linear;
};

/// A key of the base scenario set to one value in every case (the spec's [fixed] table).
struct SweepSetting {
  std::string key;    ///< dotted scenario key, as SweepParameter::key
  std::string value;  ///< the value in TOML syntax, e.g. `5.0`, `"rk4"`, `[0.0, 0.0]`
};

/// A whole sweep spec, read and checked against its base scenario.
struct SweepSpec {
  std::string name;                 ///< `name`, default the spec file's stem
  std::filesystem::path source;     ///< the spec file (relative base paths start from its folder)
  std::string text;                 ///< the spec's text (part of hash)
  std::string base;                 ///< `base` as written: "paper" or a path
  std::filesystem::path base_path;  ///< the base scenario file; empty for the embedded paper scenario
  std::string base_text;            ///< the base scenario's TOML text (part of hash)
  std::vector<SweepSetting> fixed;  ///< in key order
  SweepDesign design = SweepDesign::grid;
  std::size_t samples = 0;                                  ///< latin-hypercube: the number of cases
  std::uint64_t seed = 0;                                   ///< latin-hypercube: the random generator's seed
  std::vector<SweepParameter> parameters;                   ///< in the spec's order: the table's columns
  SyncTimeMeasure figure_sync_time = SyncTimeMeasure::max;  ///< `figures.sync_time`
  /// The cases compare the slave with the person's other leg (the base scenario, with the
  /// fixed settings, has trajectory.compare): sweep.csv has the rms_other_leg columns.
  bool compares_other_leg = false;
  /// 16 hex digits of a 64-bit FNV-1a hash of text and base_text: a sweep folder holds the
  /// results of one spec (run_sweep refuses another unless restarted).
  std::string hash;
};

/// The most cases a sweep may have (a typo in a count cannot start a sweep that never ends).
inline constexpr std::size_t kMaxSweepCases = 1'000'000;

/// Parses a spec from TOML text. `source` is the spec's file name: messages name it, and a
/// relative `base` path is read from its folder. Reads the base scenario, checks that every
/// fixed and swept key exists in it (a sweep sets keys, it does not create them) and that each
/// swept key is a number, and that the base scenario with the fixed settings is valid.
/// Throws SweepSpecError naming the spec key (and the scenario key) at fault.
[[nodiscard]] SweepSpec parse_sweep_spec(std::string_view text, const std::filesystem::path& source);

/// Reads and parses a spec file; a file that cannot be read is a SweepSpecError too.
[[nodiscard]] SweepSpec read_sweep_spec(const std::filesystem::path& path);

[[nodiscard]] std::string_view to_string(SweepDesign design) noexcept;
[[nodiscard]] std::string_view to_string(SyncTimeMeasure measure) noexcept;

}  // namespace legsync
