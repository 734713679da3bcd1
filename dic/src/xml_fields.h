#pragma once
// The elements of a small XML block (a camera's setup), flattened: each element's path of
// names from the root ("cih/frameInfo/totalFrame"), its attributes and its text (trimmed).
// Parsed by expat, which also reads UTF-16 with a byte-order mark. Malformed XML is a
// data::InputError naming the file, the block and expat's line and reason.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace kolsky::dic::detail {

struct XmlElement {
  std::string path;  // names from the root, '/'-separated, namespace prefixes dropped
  std::string name;  // the last name of the path
  std::vector<std::pair<std::string, std::string>> attributes;
  std::string text;
};

std::vector<XmlElement> parse_xml_elements(const std::string& bytes, const std::string& file,
                                           const std::string& block);

// The first element whose name (or path, when `key` holds a '/') equals `key`, or that has a
// name / id / key attribute equal to it (<Setting name="FrameRate" value="..."/>), compared
// without case and ignoring '_', '-', ' ' and '.'.
const XmlElement* find_element(const std::vector<XmlElement>& elements, const std::string& key);

// A time or rate as written (the element's text, else its value attribute): a number with an
// optional unit after it ("5e6", "200 ns", "5 MHz", "1/100000") or in a unit / units attribute.
// Returns {value, unit} with the unit lower-cased ("" when none is given); nullopt when the text is
// not a number.
std::optional<std::pair<double, std::string>> number_with_unit(const XmlElement& element);
// Converts to s (time units s, ms, us, µs, ns, ps) or Hz (Hz, kHz, MHz, fps); nullopt for an
// unknown unit.
std::optional<double> seconds(double value, const std::string& unit);
std::optional<double> hertz(double value, const std::string& unit);

}  // namespace kolsky::dic::detail
