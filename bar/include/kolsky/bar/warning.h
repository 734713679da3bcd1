#pragma once
// A named warning returned as data: readers and analyses never print (DESIGN.md); the
// pipelines print these. `code` is a stable identifier tests and scripts can match.
#include <string>
#include <vector>

namespace kolsky::bar {

struct Warning {
  std::string code;     // e.g. "coarse_time_column", "clipped_channel"
  std::string message;  // names the file, line or column where known
};

inline bool has_warning(const std::vector<Warning>& warnings, const std::string& code) {
  for (const auto& w : warnings)
    if (w.code == code) return true;
  return false;
}

}  // namespace kolsky::bar
