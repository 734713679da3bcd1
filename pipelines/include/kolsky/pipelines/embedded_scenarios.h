#pragma once
// Scenario files compiled into the binary (the demo's Specimen III at 100 MPa and its bases),
// generated at configure time from data/scenarios/study.
#include <string>
#include <vector>

namespace kolsky::pipelines {

struct EmbeddedFile {
  const char* name;
  const char* text;
};

const std::vector<EmbeddedFile>& embedded_scenarios();

}  // namespace kolsky::pipelines
