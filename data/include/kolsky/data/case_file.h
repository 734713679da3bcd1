#pragma once
// The HDF5 case file: one test's whole story (docs/case-file.md). Groups /setup, /experiment,
// /dic, /simulation, /calibration; root attribute kolsky_schema_version; SI units with the
// unit as attribute "unit" on every dataset ("1" for dimensionless).
//
// Writing is atomic and locked: update_case_file() is a one-group CaseTransaction
// (case_transaction.h): under the writer's lock it copies the file to a temporary beside it,
// replaces exactly one group there, fsyncs and renames it over the original. A failure
// (exception) anywhere leaves the original untouched. A stage never deletes or rewrites another
// stage's group; a stage writing several groups uses one CaseTransaction so they land together.
// Numeric datasets carry HDF5's Fletcher32 checksum; a read that finds a mismatch, a wrong type
// or a wrong rank throws CaseFileError naming the file and the dataset.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kolsky/data/scenario.h"

namespace kolsky::data {

inline constexpr int kCaseSchemaVersion = 1;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace detail {
struct GroupHandle;
}

// Writes datasets and attributes into one group of an open case file.
class GroupWriter {
 public:
  explicit GroupWriter(std::shared_ptr<detail::GroupHandle> group);
  GroupWriter subgroup(const std::string& name);
  void write(const std::string& name, const std::vector<double>& values, const std::string& unit);
  void write(const std::string& name, const RowMatrixXd& values, const std::string& unit);
  void write(const std::string& name, const RowMatrixXi& values, const std::string& unit);
  void write(const std::string& name, const std::vector<std::int64_t>& values,
             const std::string& unit);
  void write_strings(const std::string& name, const std::vector<std::string>& values);
  void write_text(const std::string& name, const std::string& text);
  void set_attribute(const std::string& name, double value);
  void set_attribute(const std::string& name, std::int64_t value);
  void set_attribute(const std::string& name, const std::string& value);
  std::string path() const;

 private:
  std::shared_ptr<detail::GroupHandle> group_;
};

// Replaces `group_path` (e.g. "/simulation" or "/experiment/pulses"; it must lie in one of the
// six stage groups: /setup, /experiment, /dic, /simulation, /calibration, /comparison) with what
// `write` puts in it. Creates the file if absent.
void update_case_file(const std::filesystem::path& path, const std::string& group_path,
                      const std::function<void(GroupWriter&)>& write);

// Read access. Throws CaseFileError with the file and dataset path when something is missing.
class CaseReader {
 public:
  explicit CaseReader(const std::filesystem::path& path);
  ~CaseReader();
  CaseReader(const CaseReader&) = delete;
  CaseReader& operator=(const CaseReader&) = delete;

  bool exists(const std::string& object_path) const;
  std::vector<double> read_vector(const std::string& dataset_path) const;
  RowMatrixXd read_matrix(const std::string& dataset_path) const;
  RowMatrixXi read_int_matrix(const std::string& dataset_path) const;
  std::vector<std::int64_t> read_int_vector(const std::string& dataset_path) const;
  std::vector<std::string> read_strings(const std::string& dataset_path) const;
  std::string read_text(const std::string& dataset_path) const;
  std::string unit(const std::string& dataset_path) const;
  // The dataset's dimensions (empty for a scalar).
  std::vector<std::uint64_t> shape(const std::string& dataset_path) const;
  double attribute_double(const std::string& object_path, const std::string& name) const;
  std::int64_t attribute_int(const std::string& object_path, const std::string& name) const;
  std::string attribute_string(const std::string& object_path, const std::string& name) const;
  bool has_attribute(const std::string& object_path, const std::string& name) const;
  // Every group and dataset path under `root`, sorted.
  std::vector<std::string> list(const std::string& root = "/") const;
  int schema_version() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// /setup: the resolved scenario (TOML text and a table of resolved values).
void write_setup(const std::filesystem::path& case_path, const Scenario& scenario);
Scenario read_setup(const CaseReader& reader);

}  // namespace kolsky::data
