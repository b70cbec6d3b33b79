#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace detail {
extern const std::string_view kPaperScenarioText;  // generated from scenarios/paper.toml
}

std::string_view paper_scenario_text() noexcept { return detail::kPaperScenarioText; }

Scenario paper_scenario() { return parse_scenario(paper_scenario_text(), "paper scenario (embedded)"); }

}  // namespace legsync
