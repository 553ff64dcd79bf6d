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
  LIMBNAV_FUZZ_CHECK(ScenarioToYaml(again) == yaml);
  return 0;
}
