#pragma once
// SI inside. Human-facing keys carry their unit in the name (diameter_mm, peak_MPa) and are
// converted once, at the edge, with these factors: value_SI = value_in_unit * factor.
namespace kolsky::data::units {
inline constexpr double mm = 1e-3;
inline constexpr double um = 1e-6;
inline constexpr double us = 1e-6;
inline constexpr double ns = 1e-9;
inline constexpr double MPa = 1e6;
inline constexpr double GPa = 1e9;
inline constexpr double deg = 3.14159265358979323846 / 180.0;
inline constexpr double pi = 3.14159265358979323846;
}  // namespace kolsky::data::units
