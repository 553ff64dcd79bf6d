// Scenario YAML (sim/scenario.h, what `simulate --scenario` reads): the
// text parses into a checked scenario or is refused with limbnav::Error;
// an accepted scenario survives ScenarioToYaml -> ParseScenario (the
// header's promise), and writing it again gives the same text.
#include <string>

#include "fuzz/fuzz_util.h"
#include "limbnav/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  Scenario scenario;
  if (!fuzz::Accepts([&] {
        scenario = ParseScenario(fuzz::AsText(data, size), "fuzz.yaml");
      })) {
    return 0;
  }
  const std::string yaml = ScenarioToYaml(scenario);
  const Scenario again = ParseScenario(yaml, "round-trip.yaml");
  const std::string yaml_again = ScenarioToYaml(again);
  if (yaml_again != yaml) {
    // The first line that differs, for the report.
    size_t at = 0;
    while (at < yaml.size() && at < yaml_again.size() &&
           yaml[at] == yaml_again[at]) {
      ++at;
    }
    const size_t line = yaml.rfind('\n', at) == std::string::npos
                            ? 0
                            : yaml.rfind('\n', at) + 1;
    std::fprintf(
        stderr,
        "first written:  %s\nwritten again:  %s\n",
        yaml.substr(line, yaml.find('\n', at) - line).c_str(),
        yaml_again.substr(line, yaml_again.find('\n', at) - line).c_str());
  }
  LIMBNAV_FUZZ_CHECK(yaml_again == yaml);
  return 0;
}
