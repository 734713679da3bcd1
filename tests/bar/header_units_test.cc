// Units in gauge-record headers, in every form issue 28 lists, and the refusals.
#include "kolsky/bar/header_units.h"

#include <gtest/gtest.h>

namespace kolsky::bar {
namespace {

struct Case {
  const char* header;
  Quantity quantity;
  double to_si;
};

TEST(HeaderUnits, EveryFormLabsWrite) {
  const Case cases[] = {
      {"Time/s", Quantity::time, 1.0},
      {"Time (us)", Quantity::time, 1e-6},
      {"Time(\xce\xbcs)", Quantity::time, 1e-6},
      {"time [ms]", Quantity::time, 1e-3},
      {"t_ns", Quantity::time, 1e-9},
      {"strain [\xce\xbc\xce\xb5]", Quantity::strain, 1e-6},
      {"incident_bar_signal/\xce\xbc\xce\xb5", Quantity::strain, 1e-6},
      {"signal/\xce\xb5", Quantity::strain, 1.0},
      {"gauge (\xc2\xb5\xce\xb5)", Quantity::strain, 1e-6},
      {"microstrain", Quantity::strain, 1e-6},
      {"strain ue", Quantity::strain, 1e-6},
      {"strain (%)", Quantity::strain, 1e-2},
      {"strain mm/mm", Quantity::strain, 1.0},
      {"(V)", Quantity::voltage, 1.0},
      {"Incident Bar (V)", Quantity::voltage, 1.0},
      {"mV", Quantity::voltage, 1e-3},
      {"CH1_mV", Quantity::voltage, 1e-3},
  };
  for (const Case& c : cases) {
    const UnitReading r = read_header_unit(c.header);
    ASSERT_EQ(r.status, UnitStatus::known) << c.header;
    EXPECT_EQ(r.unit.quantity, c.quantity) << c.header;
    EXPECT_DOUBLE_EQ(r.unit.to_si, c.to_si) << c.header;
  }
}

TEST(HeaderUnits, NamesWithoutUnitsAndUnknownUnits) {
  for (const char* h :
       {"Time", "incident_strain", "Channel 1", "Incident/Reflected Waveform", "kanal1", ""})
    EXPECT_EQ(read_header_unit(h).status, UnitStatus::none) << h;
  // Explicit but unknown: refused by name rather than guessed.
  const UnitReading r = read_header_unit("stress (MPa)");
  EXPECT_EQ(r.status, UnitStatus::unknown);
  EXPECT_EQ(r.token, "MPa");
  EXPECT_EQ(read_header_unit("Time/min").status, UnitStatus::unknown);
  EXPECT_EQ(name_without_unit("incident_bar_signal/\xce\xbc\xce\xb5"), "incident_bar_signal");
  EXPECT_EQ(name_without_unit("Time (us)"), "Time");
  EXPECT_EQ(name_without_unit("CH1_mV"), "CH1");
  EXPECT_EQ(name_without_unit("Time"), "Time");
}

}  // namespace
}  // namespace kolsky::bar
