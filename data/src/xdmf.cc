#include "kolsky/data/xdmf.h"

#include <sstream>

#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"

namespace kolsky::data {
namespace {

void data_item(std::ostream& out, const std::string& h5, const std::string& path, int rows,
               int cols, const char* number_type, int precision, const char* indent) {
  out << indent << "<DataItem Format=\"HDF\" NumberType=\"" << number_type << "\" Precision=\""
      << precision << "\" Dimensions=\"" << rows;
  if (cols > 0) out << " " << cols;
  out << "\">" << h5 << ":" << path << "</DataItem>\n";
}

}  // namespace

void write_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_file_name,
                const XdmfSeries& series) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n <Domain>\n";
  out << "  <Grid Name=\"" << series.name
      << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < series.times_s.size(); ++k) {
    const std::string geometry =
        series.geometry_paths.empty() ? series.geometry_path : series.geometry_paths[k];
    const int nodes = series.node_counts.empty() ? series.node_count : series.node_counts[k];
    out << "   <Grid Name=\"frame_" << k << "\" GridType=\"Uniform\">\n";
    out << "    <Time Value=\"" << series.times_s[k] << "\"/>\n";
    if (series.topology_path.empty()) {
      out << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << nodes
          << "\" NodesPerElement=\"1\"/>\n";
    } else {
      out << "    <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << series.cell_count
          << "\">\n";
      data_item(out, h5_file_name, series.topology_path, series.cell_count, 3, "Int", 8, "     ");
      out << "    </Topology>\n";
    }
    out << "    <Geometry GeometryType=\"XY\">\n";
    data_item(out, h5_file_name, geometry, nodes, 2, "Float", 8, "     ");
    out << "    </Geometry>\n";
    if (k < series.attributes.size()) {
      for (const auto& a : series.attributes[k]) {
        out << "    <Attribute Name=\"" << a.name << "\" AttributeType=\""
            << (a.components == 1 ? "Scalar" : "Vector") << "\" Center=\""
            << (a.center == XdmfCenter::node ? "Node" : "Cell") << "\">\n";
        data_item(out, h5_file_name, a.dataset_path, a.rows, a.components == 1 ? 0 : a.components,
                  "Float", 8, "     ");
        out << "    </Attribute>\n";
      }
    }
    out << "   </Grid>\n";
  }
  out << "  </Grid>\n </Domain>\n</Xdmf>\n";

  try {
    write_file_atomically(xdmf_path, out.str());
  } catch (const OutputError& e) {
    throw CaseFileError(std::string(e.what()) + " (the XDMF sidecar)");
  }
}

}  // namespace kolsky::data
