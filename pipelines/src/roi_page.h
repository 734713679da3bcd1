#pragma once
// The page served by `kolsky roi` (one HTML file, no network): the reference frame on a
// canvas, tools for include/exclude polygons and circles, and Save, which posts the shapes as
// text (roi_shapes.h) to /save. Opened with ?drive=STEPS it performs STEPS itself, as mouse
// events dispatched on the canvas at image coordinates (used by the tests): steps separated by
// ';', each `tool:NAME` (include-polygon, exclude-polygon, include-circle, exclude-circle),
// `click:X,Y`, `close` (ends the polygon) or `save`.
#include <string>

namespace kolsky::pipelines {
std::string roi_page_html();
}  // namespace kolsky::pipelines
