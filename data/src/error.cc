#include "kolsky/data/error.h"

#include <sstream>

namespace kolsky::data {
namespace {
std::string located(const std::string& file, int line, const std::string& key,
                    const std::string& what) {
  std::ostringstream out;
  out << file;
  if (line > 0) out << ':' << line;
  if (!file.empty()) out << ": ";
  if (!key.empty()) out << "key '" << key << "': ";
  out << what;
  return out.str();
}
}  // namespace

InputError::InputError(std::string file, int line, std::string key, const std::string& what)
    : std::runtime_error(located(file, line, key, what)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

}  // namespace kolsky::data
