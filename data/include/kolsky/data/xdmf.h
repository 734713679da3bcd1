#pragma once
// XDMF 2 sidecars so that ParaView opens the case file's field datasets as they are.
#include <filesystem>
#include <string>
#include <vector>

namespace kolsky::data {

enum class XdmfCenter { node, cell };

struct XdmfAttribute {
  std::string name;
  std::string dataset_path;  // in the HDF5 file
  XdmfCenter center = XdmfCenter::node;
  int rows = 0;
  int components = 1;  // 1 scalar, 2 or 3 vector, 3 (xx, yy, xy) written as a vector
};

// A triangle mesh (or a point cloud when topology_path is empty) with one grid per time.
struct XdmfSeries {
  std::string name;
  std::string geometry_path;  // rows x 2 (x, y)
  int node_count = 0;
  std::string topology_path;  // rows x 3, zero-based node indices
  int cell_count = 0;
  std::vector<double> times_s;
  std::vector<std::vector<XdmfAttribute>> attributes;  // one list per time
  // Optional per-time geometry (e.g. DIC points of differing counts); empty = geometry_path.
  std::vector<std::string> geometry_paths;
  std::vector<int> node_counts;
};

// Writes `xdmf_path` atomically; dataset references name `h5_file_name` (relative to the
// sidecar's folder).
void write_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_file_name,
                const XdmfSeries& series);

}  // namespace kolsky::data
