#include "kolsky/bar/header_units.h"

#include <cctype>
#include <utility>

namespace kolsky::bar {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t')) --b;
  return s.substr(a, b - a);
}

// Known symbols, matched after lower-casing (so "mV", "MV" and "mv" are one; no megavolts).
// Greek mu is U+03BC (ce bc), the micro sign U+00B5 (c2 b5); Latin-1 micro b5 also appears.
struct Known {
  const char* symbol;
  Quantity quantity;
  double to_si;
  bool as_last_word;  // also recognised as a bare word at the end of a name
};
const Known kKnown[] = {
    {"s", Quantity::time, 1.0, true},
    {"sec", Quantity::time, 1.0, true},
    {"seconds", Quantity::time, 1.0, false},
    {"ms", Quantity::time, 1e-3, true},
    {"us", Quantity::time, 1e-6, true},
    {"\xc2\xb5s", Quantity::time, 1e-6, true},
    {"\xce\xbcs", Quantity::time, 1e-6, true},
    {"\xb5s", Quantity::time, 1e-6, true},
    {"ns", Quantity::time, 1e-9, true},
    {"1", Quantity::strain, 1.0, false},
    {"-", Quantity::strain, 1.0, false},
    {"m/m", Quantity::strain, 1.0, true},
    {"mm/mm", Quantity::strain, 1.0, true},
    {"strain", Quantity::strain, 1.0, false},
    {"\xce\xb5", Quantity::strain, 1.0, true},
    {"%", Quantity::strain, 1e-2, false},
    {"\xce\xbc\xce\xb5", Quantity::strain, 1e-6, true},
    {"\xc2\xb5\xce\xb5", Quantity::strain, 1e-6, true},
    {"u\xce\xb5", Quantity::strain, 1e-6, true},
    {"ue", Quantity::strain, 1e-6, true},
    {"\xc2\xb5\x65", Quantity::strain, 1e-6, true},
    {"microstrain", Quantity::strain, 1e-6, true},
    {"\xc2\xb5strain", Quantity::strain, 1e-6, true},
    {"\xce\xbcstrain", Quantity::strain, 1e-6, true},
    {"ustrain", Quantity::strain, 1e-6, true},
    {"v", Quantity::voltage, 1.0, true},
    {"volt", Quantity::voltage, 1.0, true},
    {"volts", Quantity::voltage, 1.0, true},
    {"mv", Quantity::voltage, 1e-3, true},
};

const Known* find_known(const std::string& token, bool last_word) {
  const std::string t = lower(trim(token));
  for (const Known& k : kKnown)
    if (t == k.symbol && (!last_word || k.as_last_word)) return &k;
  return nullptr;
}

UnitReading known(const Known& k, const std::string& token, const std::string& header) {
  UnitReading r;
  r.status = UnitStatus::known;
  r.unit = {k.quantity, k.to_si, trim(token), header};
  return r;
}

// A unit token is short and has no blank inside ("Incident/Reflected Waveform" names a
// channel, not a unit).
bool plausible(const std::string& token) {
  const std::string t = trim(token);
  return !t.empty() && t.size() <= 16 && t.find_first_of(" \t") == std::string::npos;
}

// The explicit token: the last (...) or [...] group, else the text after the last '/'.
// Returns the token and where the unit part starts in the header.
bool explicit_token(const std::string& h, std::string* token, std::size_t* from) {
  for (auto [open, close] : {std::pair{'(', ')'}, std::pair{'[', ']'}}) {
    const std::size_t b = h.rfind(close);
    if (b == std::string::npos || trim(h.substr(b + 1)) != "") continue;
    const std::size_t a = h.rfind(open, b);
    if (a == std::string::npos) continue;
    *token = h.substr(a + 1, b - a - 1);
    *from = a;
    return plausible(*token);
  }
  const std::size_t slash = h.rfind('/');
  if (slash != std::string::npos && slash + 1 < h.size()) {
    *token = h.substr(slash + 1);
    *from = slash;
    return plausible(*token);
  }
  return false;
}

// The last word after a blank, '_' or '-' (the whole header when there is none).
std::size_t last_word_start(const std::string& h) {
  const std::size_t p = h.find_last_of(" \t_-");
  return p == std::string::npos ? 0 : p + 1;
}
}  // namespace

UnitReading read_header_unit(const std::string& header_raw) {
  const std::string h = trim(header_raw);
  if (h.empty()) return {};
  // A whole trailing word that is a known unit wins ("strain mm/mm", "Ch1 mV", "microstrain").
  const std::size_t w = last_word_start(h);
  if (const Known* k = find_known(h.substr(w), true)) return known(*k, h.substr(w), header_raw);
  std::string token;
  std::size_t from = 0;
  if (explicit_token(h, &token, &from)) {
    if (const Known* k = find_known(token, false)) return known(*k, token, header_raw);
    UnitReading r;
    r.status = UnitStatus::unknown;
    r.token = trim(token);
    return r;
  }
  return {};
}

HeaderUnit unit_by_symbol(const std::string& symbol) {
  if (const Known* k = find_known(symbol, false)) return {k->quantity, k->to_si, symbol, ""};
  return {};
}

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::time:
      return "time";
    case Quantity::strain:
      return "strain";
    case Quantity::voltage:
      return "voltage";
    case Quantity::none:
      break;
  }
  return "no unit";
}

std::string name_without_unit(const std::string& header_raw) {
  const std::string h = trim(header_raw);
  const UnitReading r = read_header_unit(h);
  if (r.status == UnitStatus::none) return h;
  const std::size_t w = last_word_start(h);
  if (w > 0 && find_known(h.substr(w), true)) return trim(h.substr(0, w - 1));
  std::string token;
  std::size_t from = 0;
  if (explicit_token(h, &token, &from)) return trim(h.substr(0, from));
  return h;
}

}  // namespace kolsky::bar
