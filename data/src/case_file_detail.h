#pragma once
// Internals shared by case_file.cc and case_transaction.cc.
#include <H5Cpp.h>

#include <filesystem>
#include <functional>
#include <mutex>
#include <string>

#include "kolsky/data/case_file.h"

namespace kolsky::data::detail {

struct GroupHandle {
  H5::Group group;
  std::string path;
};

// The HDF5 library is built without thread safety: every call from this process is made under
// this (recursive) lock, so that threads (kolsky study --jobs) never meet inside it and a fork
// never happens halfway through a call.
std::recursive_mutex& hdf5_mutex();
struct Hdf5Guard {
  std::lock_guard<std::recursive_mutex> lock{hdf5_mutex()};
};

void quiet_hdf5();  // HDF5 prints nothing; errors become exceptions with our messages
std::string hdf5_message(const H5::Exception& e);
// The descriptions on HDF5's current error stack (call first thing in a catch block).
std::string hdf5_error_stack();
int read_schema_version(H5::H5File& file, const std::string& path);
void check_stage_path(const std::string& group_path);

// A new case file at `path`: schema attribute and the five stage groups.
H5::H5File create_case(const std::filesystem::path& path);
H5::H5File open_for_writing(const std::filesystem::path& path);
// Unlinks `group_path` if present, creates it (and its parents) and lets `write` fill it.
void replace_group(H5::H5File& file, const std::string& group_path,
                   const std::function<void(GroupWriter&)>& write);
// Closes the file and every object still open in it; false if HDF5 reported a failure (its
// buffers could not be written). The library holds nothing of the file afterwards.
bool close_checked(H5::H5File& file);
void close_quietly(H5::H5File& file);

}  // namespace kolsky::data::detail
