#include "kolsky/data/case_file.h"

#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include "kolsky/data/error.h"

namespace kolsky::data {
namespace detail {
struct GroupHandle {
  H5::Group group;
  std::string path;
};
}  // namespace detail

namespace {
constexpr const char* kSchemaAttribute = "kolsky_schema_version";
constexpr std::array<const char*, 6> kStageGroups = {"/setup",      "/experiment",  "/dic",
                                                     "/simulation", "/calibration", "/comparison"};

struct QuietHdf5 {
  QuietHdf5() { H5::Exception::dontPrint(); }
};
const QuietHdf5& quiet() {
  static const QuietHdf5 q;
  return q;
}

H5::StrType utf8_string_type() {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  return type;
}

std::string hdf5_message(const H5::Exception& e) {
  return e.getFuncName() + ": " + e.getDetailMsg();
}

void write_string_attribute(H5::H5Object& object, const std::string& name,
                            const std::string& value) {
  const H5::StrType type = utf8_string_type();
  if (object.attrExists(name)) object.removeAttr(name);
  H5::Attribute attr = object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attr.write(type, value);
}

int read_schema_version(H5::H5File& file, const std::string& path) {
  if (!file.attrExists(kSchemaAttribute)) {
    throw CaseFileError(path + ": not a Kolsky case file (no " + kSchemaAttribute +
                        " attribute on /)");
  }
  int version = 0;
  file.openAttribute(kSchemaAttribute).read(H5::PredType::NATIVE_INT, &version);
  if (version > kCaseSchemaVersion) {
    throw CaseFileError(path + ": written by a newer Kolsky (case-file schema " +
                        std::to_string(version) + "; this build reads schema " +
                        std::to_string(kCaseSchemaVersion) + " and older)");
  }
  return version;
}

void check_stage_path(const std::string& group_path) {
  for (const char* stage : kStageGroups) {
    const std::string s(stage);
    if (group_path == s || group_path.rfind(s + "/", 0) == 0) return;
  }
  throw CaseFileError(
      "case-file group '" + group_path +
      "' is not inside /setup, /experiment, /dic, /simulation, /calibration or /comparison");
}

std::string temporary_path(const std::filesystem::path& path) {
  static std::atomic<int> counter{0};
  return path.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
         std::to_string(counter.fetch_add(1));
}

template <typename Scalar>
void write_dataset(H5::Group& group, const std::string& name, const Scalar* data,
                   std::vector<hsize_t> dims, const H5::PredType& type, const std::string& unit) {
  if (group.nameExists(name)) {
    throw CaseFileError("dataset '" + name + "' written twice in one group");
  }
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet set = group.createDataSet(name, type, space);
  const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t d) { return d == 0; });
  if (!empty) set.write(data, type);
  write_string_attribute(set, "unit", unit);
}

}  // namespace

GroupWriter::GroupWriter(std::shared_ptr<detail::GroupHandle> group) : group_(std::move(group)) {}

std::string GroupWriter::path() const { return group_->path; }

GroupWriter GroupWriter::subgroup(const std::string& name) {
  auto handle = std::make_shared<detail::GroupHandle>();
  handle->path = group_->path + "/" + name;
  handle->group = group_->group.nameExists(name) ? group_->group.openGroup(name)
                                                 : group_->group.createGroup(name);
  return GroupWriter(handle);
}

void GroupWriter::write(const std::string& name, const std::vector<double>& values,
                        const std::string& unit) {
  write_dataset(group_->group, name, values.data(), {values.size()}, H5::PredType::NATIVE_DOUBLE,
                unit);
}

void GroupWriter::write(const std::string& name, const RowMatrixXd& values,
                        const std::string& unit) {
  write_dataset(group_->group, name, values.data(),
                {static_cast<hsize_t>(values.rows()), static_cast<hsize_t>(values.cols())},
                H5::PredType::NATIVE_DOUBLE, unit);
}

void GroupWriter::write(const std::string& name, const RowMatrixXi& values,
                        const std::string& unit) {
  write_dataset(group_->group, name, values.data(),
                {static_cast<hsize_t>(values.rows()), static_cast<hsize_t>(values.cols())},
                H5::PredType::NATIVE_INT64, unit);
}

void GroupWriter::write(const std::string& name, const std::vector<std::int64_t>& values,
                        const std::string& unit) {
  write_dataset(group_->group, name, values.data(), {values.size()}, H5::PredType::NATIVE_INT64,
                unit);
}

void GroupWriter::write_strings(const std::string& name, const std::vector<std::string>& values) {
  const H5::StrType type = utf8_string_type();
  std::vector<const char*> pointers;
  for (const auto& v : values) pointers.push_back(v.c_str());
  const hsize_t dims[1] = {values.size()};
  H5::DataSpace space(1, dims);
  H5::DataSet set = group_->group.createDataSet(name, type, space);
  if (!values.empty()) set.write(pointers.data(), type);
  write_string_attribute(set, "unit", "text");
}

void GroupWriter::write_text(const std::string& name, const std::string& text) {
  const H5::StrType type = utf8_string_type();
  H5::DataSet set = group_->group.createDataSet(name, type, H5::DataSpace(H5S_SCALAR));
  set.write(text, type);
  write_string_attribute(set, "unit", "text");
}

void GroupWriter::set_attribute(const std::string& name, double value) {
  if (group_->group.attrExists(name)) group_->group.removeAttr(name);
  group_->group.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_DOUBLE, &value);
}

void GroupWriter::set_attribute(const std::string& name, std::int64_t value) {
  if (group_->group.attrExists(name)) group_->group.removeAttr(name);
  group_->group.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_INT64, &value);
}

void GroupWriter::set_attribute(const std::string& name, const std::string& value) {
  write_string_attribute(group_->group, name, value);
}

void update_case_file(const std::filesystem::path& path, const std::string& group_path,
                      const std::function<void(GroupWriter&)>& write) {
  quiet();
  check_stage_path(group_path);
  const std::string tmp = temporary_path(path);
  try {
    if (std::filesystem::exists(path)) {
      {
        H5::H5File existing;
        try {
          existing.openFile(path.string(), H5F_ACC_RDONLY);
        } catch (const H5::Exception&) {
          throw CaseFileError(path.string() + ": not an HDF5 file; refusing to overwrite it");
        }
        read_schema_version(existing, path.string());
      }
      std::filesystem::copy_file(path, tmp, std::filesystem::copy_options::overwrite_existing);
    } else {
      if (path.has_parent_path() && !std::filesystem::exists(path.parent_path())) {
        throw CaseFileError(path.string() + ": folder '" + path.parent_path().string() +
                            "' does not exist");
      }
      H5::H5File created(tmp, H5F_ACC_TRUNC);
      const int version = kCaseSchemaVersion;
      created.createAttribute(kSchemaAttribute, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_INT, &version);
      for (const char* stage : kStageGroups) created.createGroup(stage);
    }
    {
      H5::H5File file(tmp, H5F_ACC_RDWR);
      // Create the parents, replace the group itself.
      std::string parent;
      std::size_t start = 1;
      while (true) {
        const std::size_t slash = group_path.find('/', start);
        if (slash == std::string::npos) break;
        parent = group_path.substr(0, slash);
        if (!file.nameExists(parent)) file.createGroup(parent);
        start = slash + 1;
      }
      if (file.nameExists(group_path)) file.unlink(group_path);
      auto handle = std::make_shared<detail::GroupHandle>();
      handle->path = group_path;
      handle->group = file.createGroup(group_path);
      GroupWriter writer(handle);
      write(writer);
      handle->group.close();
      file.flush(H5F_SCOPE_GLOBAL);
    }
    std::filesystem::rename(tmp, path);
  } catch (const H5::Exception& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw CaseFileError(path.string() + ": writing " + group_path + " failed: " + hdf5_message(e));
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

struct CaseReader::Impl {
  H5::H5File file;
  int version = 0;
};

CaseReader::CaseReader(const std::filesystem::path& path) : path_(path), impl_(new Impl) {
  quiet();
  if (!std::filesystem::exists(path)) throw CaseFileError(path.string() + ": no such case file");
  try {
    impl_->file.openFile(path.string(), H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    throw CaseFileError(path.string() + ": not an HDF5 file");
  }
  impl_->version = read_schema_version(impl_->file, path.string());
}

CaseReader::~CaseReader() = default;

int CaseReader::schema_version() const { return impl_->version; }

bool CaseReader::exists(const std::string& object_path) const {
  if (object_path == "/") return true;
  // nameExists fails when an intermediate link is missing: check each level.
  std::size_t start = 1;
  while (true) {
    const std::size_t slash = object_path.find('/', start);
    const std::string prefix = object_path.substr(0, slash);
    if (!impl_->file.nameExists(prefix)) return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

namespace {
H5::DataSet open_dataset(H5::H5File& file, const std::filesystem::path& path,
                         const std::string& dataset_path) {
  try {
    return file.openDataSet(dataset_path);
  } catch (const H5::Exception&) {
    throw CaseFileError(path.string() + ": no dataset " + dataset_path);
  }
}

std::vector<hsize_t> dims_of(const H5::DataSet& set) {
  H5::DataSpace space = set.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  if (!dims.empty()) space.getSimpleExtentDims(dims.data());
  return dims;
}
}  // namespace

std::vector<double> CaseReader::read_vector(const std::string& dataset_path) const {
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  const auto dims = dims_of(set);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<double> out(n);
  if (n > 0) set.read(out.data(), H5::PredType::NATIVE_DOUBLE);
  return out;
}

std::vector<std::int64_t> CaseReader::read_int_vector(const std::string& dataset_path) const {
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  const auto dims = dims_of(set);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<std::int64_t> out(n);
  if (n > 0) set.read(out.data(), H5::PredType::NATIVE_INT64);
  return out;
}

RowMatrixXd CaseReader::read_matrix(const std::string& dataset_path) const {
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  const auto dims = dims_of(set);
  if (dims.size() != 2) throw CaseFileError(path_.string() + ": " + dataset_path + " is not 2-D");
  RowMatrixXd out(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (out.size() > 0) set.read(out.data(), H5::PredType::NATIVE_DOUBLE);
  return out;
}

RowMatrixXi CaseReader::read_int_matrix(const std::string& dataset_path) const {
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  const auto dims = dims_of(set);
  if (dims.size() != 2) throw CaseFileError(path_.string() + ": " + dataset_path + " is not 2-D");
  RowMatrixXi out(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (out.size() > 0) set.read(out.data(), H5::PredType::NATIVE_INT64);
  return out;
}

std::vector<std::string> CaseReader::read_strings(const std::string& dataset_path) const {
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  const auto dims = dims_of(set);
  const hsize_t n = dims.empty() ? 1 : dims[0];
  std::vector<char*> pointers(n, nullptr);
  const H5::StrType type = utf8_string_type();
  std::vector<std::string> out;
  if (n == 0) return out;
  set.read(pointers.data(), type);
  for (char* p : pointers) out.emplace_back(p != nullptr ? p : "");
  H5::DataSet::vlenReclaim(pointers.data(), type, set.getSpace());
  return out;
}

std::string CaseReader::read_text(const std::string& dataset_path) const {
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  const H5::StrType type = utf8_string_type();
  std::string text;
  set.read(text, type);
  return text;
}

std::string CaseReader::attribute_string(const std::string& object_path,
                                         const std::string& name) const {
  try {
    H5::Attribute attr = impl_->file.openGroup(object_path).openAttribute(name);
    const H5::StrType type = utf8_string_type();
    std::string value;
    attr.read(type, value);
    return value;
  } catch (const H5::Exception&) {
  }
  try {
    H5::Attribute attr = impl_->file.openDataSet(object_path).openAttribute(name);
    const H5::StrType type = utf8_string_type();
    std::string value;
    attr.read(type, value);
    return value;
  } catch (const H5::Exception&) {
    throw CaseFileError(path_.string() + ": no string attribute '" + name + "' on " + object_path);
  }
}

std::string CaseReader::unit(const std::string& dataset_path) const {
  return attribute_string(dataset_path, "unit");
}

namespace {
template <typename T>
T read_numeric_attribute(H5::H5File& file, const std::filesystem::path& path,
                         const std::string& object_path, const std::string& name,
                         const H5::PredType& type) {
  T value{};
  try {
    file.openGroup(object_path).openAttribute(name).read(type, &value);
    return value;
  } catch (const H5::Exception&) {
  }
  try {
    file.openDataSet(object_path).openAttribute(name).read(type, &value);
    return value;
  } catch (const H5::Exception&) {
    throw CaseFileError(path.string() + ": no attribute '" + name + "' on " + object_path);
  }
}
}  // namespace

double CaseReader::attribute_double(const std::string& object_path, const std::string& name) const {
  return read_numeric_attribute<double>(impl_->file, path_, object_path, name,
                                        H5::PredType::NATIVE_DOUBLE);
}

std::int64_t CaseReader::attribute_int(const std::string& object_path,
                                       const std::string& name) const {
  return read_numeric_attribute<std::int64_t>(impl_->file, path_, object_path, name,
                                              H5::PredType::NATIVE_INT64);
}

bool CaseReader::has_attribute(const std::string& object_path, const std::string& name) const {
  if (!exists(object_path)) return false;
  return H5Aexists_by_name(impl_->file.getId(), object_path.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {
herr_t collect(hid_t, const char* name, const H5O_info_t*, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  if (std::string(name) != ".") out->push_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> CaseReader::list(const std::string& root) const {
  std::vector<std::string> names;
  H5Ovisit_by_name(impl_->file.getId(), root.c_str(), H5_INDEX_NAME, H5_ITER_INC, collect, &names,
                   H5P_DEFAULT);
  std::string prefix = root == "/" ? "/" : root + "/";
  for (auto& n : names) n = prefix + n;
  std::sort(names.begin(), names.end());
  return names;
}

void write_setup(const std::filesystem::path& case_path, const Scenario& scenario) {
  update_case_file(case_path, "/setup", [&](GroupWriter& setup) {
    setup.set_attribute("name", scenario.name);
    setup.write_text("scenario_toml", scenario.resolved_toml);
    GroupWriter values = setup.subgroup("resolved");
    std::vector<std::string> keys, file_values, file_units, si_units, sources;
    std::vector<double> si_values;
    std::vector<std::int64_t> assumed;
    for (const auto& r : scenario.resolved) {
      keys.push_back(r.key);
      file_values.push_back(r.file_value);
      file_units.push_back(r.file_unit);
      si_values.push_back(r.value_si);
      si_units.push_back(r.si_unit);
      assumed.push_back(r.assumed ? 1 : 0);
      sources.push_back(r.source);
    }
    values.write_strings("key", keys);
    values.write_strings("file_value", file_values);
    values.write_strings("file_unit", file_units);
    values.write("value_si", si_values, "see si_unit");
    values.write_strings("si_unit", si_units);
    values.write("assumed", assumed, "1");
    values.write_strings("source", sources);
  });
}

Scenario read_setup(const CaseReader& reader) {
  if (!reader.exists("/setup/scenario_toml")) {
    throw CaseFileError(reader.path().string() +
                        ": /setup/scenario_toml is missing (no scenario stored yet)");
  }
  return parse_scenario(reader.read_text("/setup/scenario_toml"),
                        reader.path().string() + ":/setup/scenario_toml");
}

}  // namespace kolsky::data
