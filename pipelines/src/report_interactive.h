#pragma once
// Internal: the report's interactive viewer (report_interactive.cc, its page script
// pipelines/assets/report_viewer.js). Every DIC frame of /dic with the simulated field at the
// same time (/simulation/frames, the nearest stored time) and their difference, the cracks of
// each frame (/dic/cracks, /comparison/cracks, /simulation/cracks), and the pulses with a
// cursor at the frame's time. Data are inline: a JSON block and the fields as base64 of 16-bit
// codes. The fields' size is bounded by embedding every `stride`-th grid point in both
// directions, the smallest stride that fits `field_chars`; every frame is kept.
#include <cstddef>
#include <string>

#include "kolsky/data/case_file.h"
#include "report_builder.h"

namespace kolsky::pipelines::detail {

struct ViewerLimits {
  // Base64 characters of the embedded fields at most (the rest of the page is extra).
  std::size_t field_chars = 20'000'000;
};

struct ViewerData {
  std::string json;           // everything but the fields (schema: report_viewer.js, "data")
  std::string fields_base64;  // frames x fields x points uint16 codes, little-endian
  int frames = 0;
  int grid_points = 0;      // points of /dic
  int embedded_points = 0;  // points embedded (every stride-th row and column)
  int stride = 1;
  bool simulated = false;  // the simulated fields are embedded
};

// Empty `json` when the case file holds no /dic. Reads /dic with read_dic (dic_reader.h).
ViewerData viewer_data(const data::CaseReader& reader, const ViewerLimits& limits);

// Appends the viewer's section; lists what it lacks as missing.
void report_interactive(const data::CaseReader& reader, ReportBuilder& out,
                        const ViewerLimits& limits = {});

// The page script and style, embedded at build time from pipelines/assets/ (CMake).
const char* report_viewer_script();
const char* report_viewer_style();

}  // namespace kolsky::pipelines::detail
