#include "kolsky/data/case_file.h"

#include <H5Cpp.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "case_file_detail.h"
#include "kolsky/data/case_transaction.h"
#include "kolsky/data/error.h"

namespace kolsky::data {
namespace detail {
namespace {
constexpr const char* kSchemaAttribute = "kolsky_schema_version";
constexpr std::array<const char*, 6> kStageGroups = {"/setup",      "/experiment",  "/dic",
                                                     "/simulation", "/calibration", "/comparison"};
// Chunks of about 1 MiB: the Fletcher32 checksum needs chunked datasets; a dataset up to this
// size is one chunk.
constexpr hsize_t kChunkElements = 131072;

H5::StrType utf8_string_type() {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  return type;
}

void write_string_attribute(H5::H5Object& object, const std::string& name,
                            const std::string& value) {
  const H5::StrType type = utf8_string_type();
  if (object.attrExists(name)) object.removeAttr(name);
  H5::Attribute attr = object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attr.write(type, value);
}

// Every object of the file is closed with it (a failed close then leaves nothing open for the
// library to flush again at exit).
H5::FileAccPropList strong_close() {
  H5::FileAccPropList fapl;
  fapl.setFcloseDegree(H5F_CLOSE_STRONG);
  return fapl;
}

herr_t collect_error(unsigned, const H5E_error2_t* error, void* data) {
  auto* text = static_cast<std::string*>(data);
  if (error->desc != nullptr && *error->desc != '\0') {
    if (!text->empty()) *text += "; ";
    *text += error->desc;
  }
  return 0;
}
}  // namespace

std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex m;
  return m;
}

void quiet_hdf5() {
  static const bool quiet = [] {
    H5::Exception::dontPrint();
    return true;
  }();
  (void)quiet;
}

std::string hdf5_message(const H5::Exception& e) {
  return e.getFuncName() + ": " + e.getDetailMsg();
}

std::string hdf5_error_stack() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &text);
  return text;
}

int read_schema_version(H5::H5File& file, const std::string& path) {
  if (!file.attrExists(kSchemaAttribute)) {
    throw CaseFileError(path + ": not a Kolsky case file (no " + kSchemaAttribute +
                        " attribute on /)");
  }
  int version = 0;
  H5::Attribute attr = file.openAttribute(kSchemaAttribute);
  if (attr.getTypeClass() != H5T_INTEGER) {
    throw CaseFileError(path + ": attribute " + kSchemaAttribute + " on / is not an integer");
  }
  attr.read(H5::PredType::NATIVE_INT, &version);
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

H5::H5File create_case(const std::filesystem::path& path) {
  H5::H5File created(path.string(), H5F_ACC_EXCL, H5::FileCreatPropList::DEFAULT, strong_close());
  const int version = kCaseSchemaVersion;
  created.createAttribute(kSchemaAttribute, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_INT, &version);
  for (const char* stage : kStageGroups) created.createGroup(stage);
  return created;
}

H5::H5File open_for_writing(const std::filesystem::path& path) {
  return H5::H5File(path.string(), H5F_ACC_RDWR, H5::FileCreatPropList::DEFAULT, strong_close());
}

void replace_group(H5::H5File& file, const std::string& group_path,
                   const std::function<void(GroupWriter&)>& write) {
  // Create the parents, replace the group itself.
  std::size_t start = 1;
  while (true) {
    const std::size_t slash = group_path.find('/', start);
    if (slash == std::string::npos) break;
    const std::string parent = group_path.substr(0, slash);
    if (!file.nameExists(parent)) file.createGroup(parent);
    start = slash + 1;
  }
  if (file.nameExists(group_path)) file.unlink(group_path);
  auto handle = std::make_shared<GroupHandle>();
  handle->path = group_path;
  handle->group = file.createGroup(group_path);
  GroupWriter writer(handle);
  write(writer);
  handle->group.close();
}

bool close_checked(H5::H5File& file) {
  const hid_t id = file.getId();
  if (id < 0 || H5Iis_valid(id) <= 0) return true;
  // Take the id from the C++ object so that its destructor does not close it again.
  H5Iinc_ref(id);
  try {
    file.close();
  } catch (const H5::Exception&) {
  }
  // Once, whatever it returns: after a failed close the id is gone (HDF5 1.10 removes it before
  // flushing), and touching it again crashes.
  return H5Fclose(id) >= 0;
}

void close_quietly(H5::H5File& file) { (void)close_checked(file); }

}  // namespace detail

namespace {
using detail::hdf5_message;
using detail::kChunkElements;
using detail::utf8_string_type;
using detail::write_string_attribute;

// Numeric datasets are chunked with the Fletcher32 checksum filter, so that a changed byte is
// found on read (CaseReader names the dataset). Empty datasets hold no data and stay contiguous.
H5::DSetCreatPropList checksummed_layout(const std::vector<hsize_t>& dims) {
  H5::DSetCreatPropList plist;
  const bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t d) { return d == 0; });
  if (empty || dims.empty()) return plist;
  std::vector<hsize_t> chunk(dims.size());
  hsize_t inner = 1;
  for (std::size_t k = dims.size(); k-- > 1;) {
    chunk[k] = std::min(dims[k], kChunkElements);
    inner *= chunk[k];
  }
  chunk[0] = std::max<hsize_t>(1, std::min(dims[0], kChunkElements / std::max<hsize_t>(1, inner)));
  plist.setChunk(static_cast<int>(chunk.size()), chunk.data());
  plist.setFletcher32();
  return plist;
}

template <typename Scalar>
void write_dataset(H5::Group& group, const std::string& name, const Scalar* data,
                   std::vector<hsize_t> dims, const H5::PredType& type, const std::string& unit) {
  if (group.nameExists(name)) {
    throw CaseFileError("dataset '" + name + "' written twice in one group");
  }
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet set = group.createDataSet(name, type, space, checksummed_layout(dims));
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
  CaseTransaction transaction(path);
  transaction.replace(group_path, write);
  transaction.commit();
}

struct CaseReader::Impl {
  H5::H5File file;
  int version = 0;
};

CaseReader::CaseReader(const std::filesystem::path& path) : path_(path), impl_(new Impl) {
  const detail::Hdf5Guard guard;
  detail::quiet_hdf5();
  if (!std::filesystem::exists(path)) throw CaseFileError(path.string() + ": no such case file");
  if (std::filesystem::is_directory(path)) {
    throw CaseFileError(path.string() + " is a folder, not a case file");
  }
  try {
    impl_->file.openFile(path.string(), H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    throw CaseFileError(path.string() + ": not an HDF5 file");
  }
  impl_->version = detail::read_schema_version(impl_->file, path.string());
}

CaseReader::~CaseReader() {
  const detail::Hdf5Guard guard;
  impl_.reset();
}

int CaseReader::schema_version() const {
  const detail::Hdf5Guard guard;
  return impl_->version;
}

bool CaseReader::exists(const std::string& object_path) const {
  const detail::Hdf5Guard guard;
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

const char* type_class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER:
      return "integers";
    case H5T_FLOAT:
      return "floating-point numbers";
    case H5T_STRING:
      return "text";
    case H5T_COMPOUND:
      return "a compound type";
    case H5T_ENUM:
      return "an enumeration";
    case H5T_ARRAY:
      return "an array type";
    case H5T_VLEN:
      return "variable-length sequences";
    default:
      return "a non-numeric type";
  }
}

// A numeric read must meet a numeric dataset: text or a compound type is named, not passed on
// to HDF5's conversion (which fails without saying which dataset).
void expect_numeric(const H5::DataSet& set, const std::filesystem::path& path,
                    const std::string& dataset_path) {
  const H5T_class_t c = set.getTypeClass();
  if (c != H5T_INTEGER && c != H5T_FLOAT) {
    throw CaseFileError(path.string() + ": dataset " + dataset_path + " holds " +
                        type_class_name(c) + ", not numbers");
  }
}

// Kolsky's text datasets are variable-length strings.
void expect_variable_text(const H5::DataSet& set, const std::filesystem::path& path,
                          const std::string& dataset_path) {
  const H5T_class_t c = set.getTypeClass();
  if (c != H5T_STRING || !set.getStrType().isVariableStr()) {
    throw CaseFileError(path.string() + ": dataset " + dataset_path + " holds " +
                        (c == H5T_STRING ? "fixed-length text" : type_class_name(c)) +
                        ", not variable-length text");
  }
}

// Reads the whole dataset; a checksum mismatch or any other read failure names the dataset.
template <typename T>
void read_all(const H5::DataSet& set, T* out, const H5::DataType& type,
              const std::filesystem::path& path, const std::string& dataset_path) {
  try {
    set.read(out, type);
  } catch (const H5::Exception& e) {
    const std::string stack = detail::hdf5_error_stack();
    if (stack.find("Fletcher32") != std::string::npos ||
        stack.find("checksum") != std::string::npos) {
      throw CaseFileError(path.string() + ": dataset " + dataset_path +
                          " is damaged: its Fletcher32 checksum does not match the stored data "
                          "(the file changed after it was written)");
    }
    throw CaseFileError(path.string() + ": reading dataset " + dataset_path +
                        " failed: " + (stack.empty() ? hdf5_message(e) : stack));
  }
}

template <typename T>
std::vector<T> read_flat(H5::H5File& file, const std::filesystem::path& path,
                         const std::string& dataset_path, const H5::PredType& type) {
  H5::DataSet set = open_dataset(file, path, dataset_path);
  expect_numeric(set, path, dataset_path);
  const auto dims = dims_of(set);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> out(n);
  if (n > 0) read_all(set, out.data(), type, path, dataset_path);
  return out;
}

template <typename Matrix>
Matrix read_2d(H5::H5File& file, const std::filesystem::path& path, const std::string& dataset_path,
               const H5::PredType& type) {
  H5::DataSet set = open_dataset(file, path, dataset_path);
  expect_numeric(set, path, dataset_path);
  const auto dims = dims_of(set);
  if (dims.size() != 2) {
    throw CaseFileError(path.string() + ": " + dataset_path + " is not 2-D (it has " +
                        std::to_string(dims.size()) + " dimensions)");
  }
  Matrix out(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (out.size() > 0) read_all(set, out.data(), type, path, dataset_path);
  return out;
}
}  // namespace

std::vector<double> CaseReader::read_vector(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  return read_flat<double>(impl_->file, path_, dataset_path, H5::PredType::NATIVE_DOUBLE);
}

std::vector<std::int64_t> CaseReader::read_int_vector(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  return read_flat<std::int64_t>(impl_->file, path_, dataset_path, H5::PredType::NATIVE_INT64);
}

RowMatrixXd CaseReader::read_matrix(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  return read_2d<RowMatrixXd>(impl_->file, path_, dataset_path, H5::PredType::NATIVE_DOUBLE);
}

RowMatrixXi CaseReader::read_int_matrix(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  return read_2d<RowMatrixXi>(impl_->file, path_, dataset_path, H5::PredType::NATIVE_INT64);
}

std::vector<std::string> CaseReader::read_strings(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  expect_variable_text(set, path_, dataset_path);
  const auto dims = dims_of(set);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<char*> pointers(n, nullptr);
  const H5::StrType type = utf8_string_type();
  std::vector<std::string> out;
  if (n == 0) return out;
  read_all(set, pointers.data(), type, path_, dataset_path);
  for (char* p : pointers) out.emplace_back(p != nullptr ? p : "");
  H5::DataSet::vlenReclaim(pointers.data(), type, set.getSpace());
  return out;
}

std::string CaseReader::read_text(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  H5::DataSet set = open_dataset(impl_->file, path_, dataset_path);
  expect_variable_text(set, path_, dataset_path);
  if (set.getSpace().getSimpleExtentNpoints() != 1) {
    throw CaseFileError(path_.string() + ": dataset " + dataset_path +
                        " is not one text (it holds " +
                        std::to_string(set.getSpace().getSimpleExtentNpoints()) + " elements)");
  }
  const H5::StrType type = utf8_string_type();
  std::string text;
  try {
    set.read(text, type);
  } catch (const H5::Exception& e) {
    throw CaseFileError(path_.string() + ": reading dataset " + dataset_path +
                        " failed: " + hdf5_message(e));
  }
  return text;
}

std::string CaseReader::attribute_string(const std::string& object_path,
                                         const std::string& name) const {
  const detail::Hdf5Guard guard;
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

std::vector<std::uint64_t> CaseReader::shape(const std::string& dataset_path) const {
  const detail::Hdf5Guard guard;
  const auto dims = dims_of(open_dataset(impl_->file, path_, dataset_path));
  return std::vector<std::uint64_t>(dims.begin(), dims.end());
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
  const detail::Hdf5Guard guard;
  return read_numeric_attribute<double>(impl_->file, path_, object_path, name,
                                        H5::PredType::NATIVE_DOUBLE);
}

std::int64_t CaseReader::attribute_int(const std::string& object_path,
                                       const std::string& name) const {
  const detail::Hdf5Guard guard;
  return read_numeric_attribute<std::int64_t>(impl_->file, path_, object_path, name,
                                              H5::PredType::NATIVE_INT64);
}

bool CaseReader::has_attribute(const std::string& object_path, const std::string& name) const {
  const detail::Hdf5Guard guard;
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
  const detail::Hdf5Guard guard;
  std::vector<std::string> names;
  H5Ovisit_by_name(impl_->file.getId(), root.c_str(), H5_INDEX_NAME, H5_ITER_INC, collect, &names,
                   H5P_DEFAULT);
  std::string prefix = root == "/" ? "/" : root + "/";
  for (auto& n : names) n = prefix + n;
  std::sort(names.begin(), names.end());
  return names;
}

void write_setup(const std::filesystem::path& case_path, const Scenario& scenario) {
  CaseTransaction transaction(case_path);
  write_setup(transaction, scenario);
  transaction.commit();
}

void write_setup(CaseTransaction& transaction, const Scenario& scenario) {
  transaction.replace("/setup", [&](GroupWriter& setup) {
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
