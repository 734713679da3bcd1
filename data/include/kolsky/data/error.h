#pragma once
// Errors for bad input and I/O. Always-on checks throw these; programmer errors use assert.
#include <stdexcept>
#include <string>

namespace kolsky::data {

// Bad user input: a scenario key, a data file line, a command-line value. The message names
// the file, the line (when known) and the key or value.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& what);
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 0 when unknown
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_ = 0;
  std::string key_;
};

// A case file that cannot be read or written (missing, not a Kolsky case file, newer schema,
// missing dataset).
class CaseFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kolsky::data
