#include "xml_fields.h"

#include <expat.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "kolsky/data/error.h"

namespace kolsky::dic::detail {

namespace {

const char* local(const char* name) {
  const char* colon = std::strrchr(name, ':');
  return colon ? colon + 1 : name;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string folded(const std::string& s) {
  std::string out;
  for (unsigned char c : s)
    if (c != '_' && c != '-' && c != ' ' && c != '.')
      out.push_back(static_cast<char>(std::tolower(c)));
  return out;
}

struct Parse {
  std::vector<XmlElement> elements;
  std::vector<std::size_t> open;  // indices of the open elements
  std::vector<std::string> names;
};

}  // namespace

std::vector<XmlElement> parse_xml_elements(const std::string& bytes, const std::string& file,
                                           const std::string& block) {
  Parse p;
  XML_Parser parser = XML_ParserCreate(nullptr);
  XML_SetUserData(parser, &p);
  XML_SetElementHandler(
      parser,
      [](void* d, const XML_Char* n, const XML_Char** a) {
        auto* q = static_cast<Parse*>(d);
        q->names.emplace_back(local(n));
        XmlElement e;
        e.name = q->names.back();
        for (const auto& s : q->names) e.path += (e.path.empty() ? "" : "/") + s;
        for (int i = 0; a[i]; i += 2) e.attributes.emplace_back(local(a[i]), a[i + 1]);
        q->open.push_back(q->elements.size());
        q->elements.push_back(std::move(e));
      },
      [](void* d, const XML_Char*) {
        auto* q = static_cast<Parse*>(d);
        auto& e = q->elements[q->open.back()];
        e.text = trim(e.text);
        q->open.pop_back();
        q->names.pop_back();
      });
  XML_SetCharacterDataHandler(parser, [](void* d, const XML_Char* s, int len) {
    auto* q = static_cast<Parse*>(d);
    if (!q->open.empty()) q->elements[q->open.back()].text.append(s, static_cast<std::size_t>(len));
  });
  const bool ok =
      XML_Parse(parser, bytes.data(), static_cast<int>(bytes.size()), 1) != XML_STATUS_ERROR;
  const std::string why = ok ? "" : XML_ErrorString(XML_GetErrorCode(parser));
  const auto line = XML_GetCurrentLineNumber(parser);
  XML_ParserFree(parser);
  if (!ok) {
    throw data::InputError(
        file, 0, block, "malformed XML at line " + std::to_string(line) + " of the block: " + why);
  }
  return std::move(p.elements);
}

const XmlElement* find_element(const std::vector<XmlElement>& elements, const std::string& key) {
  const bool by_path = key.find('/') != std::string::npos;
  const std::string k = folded(key);
  for (const auto& e : elements) {
    if (by_path) {
      // Compare the key with the end of the path, segment-aligned.
      const std::string p = folded(e.path);
      if (p.size() >= k.size() && p.compare(p.size() - k.size(), k.size(), k) == 0 &&
          (p.size() == k.size() || p[p.size() - k.size() - 1] == '/'))
        return &e;
    } else if (folded(e.name) == k) {
      return &e;
    } else {
      for (const auto& [name, value] : e.attributes) {
        const std::string n = folded(name);
        if ((n == "name" || n == "id" || n == "key") && folded(value) == k) return &e;
      }
    }
  }
  return nullptr;
}

std::optional<std::pair<double, std::string>> number_with_unit(const XmlElement& element) {
  std::string t = element.text;
  if (t.empty()) {
    for (const auto& [name, value] : element.attributes)
      if (folded(name) == "value") t = trim(value);
  }
  if (t.empty()) return std::nullopt;
  const char* begin = t.c_str();
  char* end = nullptr;
  double v = std::strtod(begin, &end);
  if (end == begin) return std::nullopt;
  std::string rest = trim(end);
  if (!rest.empty() && rest[0] == '/') {  // "1/100000"
    const char* d = rest.c_str() + 1;
    char* e2 = nullptr;
    const double den = std::strtod(d, &e2);
    if (e2 == d || den == 0.0) return std::nullopt;
    v /= den;
    rest = trim(e2);
  }
  std::string unit = rest;
  if (unit.empty()) {
    for (const auto& [name, value] : element.attributes) {
      std::string n = name;
      std::transform(n.begin(), n.end(), n.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      if (n == "unit" || n == "units") unit = trim(value);
    }
  }
  std::transform(unit.begin(), unit.end(), unit.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return std::make_pair(v, unit);
}

std::optional<double> seconds(double value, const std::string& unit) {
  if (unit == "s" || unit == "sec") return value;
  if (unit == "ms") return value * 1e-3;
  if (unit == "us" || unit == "\xc2\xb5s" || unit == "\xce\xbcs") return value * 1e-6;
  if (unit == "ns") return value * 1e-9;
  if (unit == "ps") return value * 1e-12;
  return std::nullopt;
}

std::optional<double> hertz(double value, const std::string& unit) {
  if (unit == "hz" || unit == "fps" || unit == "1/s") return value;
  if (unit == "khz") return value * 1e3;
  if (unit == "mhz") return value * 1e6;
  return std::nullopt;
}

}  // namespace kolsky::dic::detail
