#include "plumbing/xdmf.hpp"

#include <cstdio>
#include <initializer_list>
#include <sstream>

#include "core/text.hpp"
#include "plumbing/h5.hpp"

namespace cgc::plumbing {
namespace {

/// A number that reads back to the same double.
std::string num(double v) { return exact_text(v); }

/// A DataItem naming dataset `path` of `h5`; run.h5 stores every dataset as native
/// doubles (h5.cpp), which XDMF calls Float of precision 8.
std::string h5_item(const std::string& h5, const std::string& path, const std::string& dims) {
  return "<DataItem Dimensions=\"" + dims +
         "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + h5 + ":" + path +
         "</DataItem>";
}

std::string attribute(const std::string& name, const char* type, const char* centre,
                      const std::string& item) {
  return "<Attribute Name=\"" + name + "\" AttributeType=\"" + type + "\" Center=\"" + centre +
         "\">" + item + "</Attribute>";
}

/// A uniform grid called `name` made of `parts` (topology, geometry, attributes).
void uniform_grid(std::ostream& out, const char* name, std::initializer_list<std::string> parts) {
  out << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
  for (const std::string& part : parts) out << "     " << part << "\n";
  out << "    </Grid>\n";
}

// The particles as points with no connectivity: ParaView's XDMF Reader makes a vertex of
// each, its Xdmf3 readers the points alone (bench/xdmf/pvpython_check shows both).
void particles(std::ostream& out, const std::string& h5, const std::string& base, std::size_t n) {
  const std::string rows = std::to_string(n), p = base + "/particles/";
  uniform_grid(
      out, "particles",
      {"<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + rows +
           "\" NodesPerElement=\"1\"/>",
       "<Geometry GeometryType=\"XYZ\">" + h5_item(h5, p + "position", rows + " 3") + "</Geometry>",
       attribute("velocity", "Vector", "Node", h5_item(h5, p + "velocity", rows + " 3")),
       attribute("radius", "Scalar", "Node", h5_item(h5, p + "radius", rows))});
}

/// Three numbers inline, z first.
std::string zyx_item(const char* name, const Vec3& v) {
  return std::string("<DataItem Name=\"") + name +
         "\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" + num(v.z) +
         " " + num(v.y) + " " + num(v.x) + "</DataItem>";
}

// The fields are cell values (finite volumes) stored [nz][ny][nx]. They go on the grid of
// cell corners as Cell attributes: ParaView's XDMF readers lay a cell attribute of
// Dimensions "nz ny nx" onto the image's cells x fastest, which is the arrays' C order,
// so they are shown unreordered and undistorted, and the grid covers the box exactly, the
// particles inside it. As Node attributes on a grid of cell centres they would read as
// well, but the grid would stop half a cell short of every wall and ParaView would
// interpolate between centres as if the values were point samples. XDMF lists the slowest
// axis first: Dimensions, Origin and DxDyDz go z, y, x, the order of the arrays' shape.
void fields(std::ostream& out, const std::string& h5, const std::string& base, const Grid& g) {
  const auto zyx = [](int x, int y, int z) {
    return std::to_string(z) + " " + std::to_string(y) + " " + std::to_string(x);
  };
  const std::string cells = zyx(g.nx, g.ny, g.nz), f = base + "/fields/";
  uniform_grid(
      out, "gas",
      {"<Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" + zyx(g.nx + 1, g.ny + 1, g.nz + 1) +
           "\"/>",
       "<Geometry GeometryType=\"ORIGIN_DXDYDZ\">" + zyx_item("Origin", g.lo) +
           zyx_item("Spacing", g.spacing()) + "</Geometry>",
       attribute("porosity", "Scalar", "Cell", h5_item(h5, f + "porosity", cells)),
       attribute("pressure", "Scalar", "Cell", h5_item(h5, f + "pressure", cells)),
       attribute("gas_velocity", "Vector", "Cell", h5_item(h5, f + "gas_velocity", cells + " 3"))});
}

}  // namespace

std::string xdmf_document(const std::string& h5_name, std::span<const XdmfFrame> frames,
                          const Grid* grid) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" ?>\n"
      << "<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::string base = frame_group(k);
    out << "   <Grid Name=\"frame_" << k
        << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
        << "    <Time Value=\"" << num(frames[k].time) << "\"/>\n";
    particles(out, h5_name, base, frames[k].particles);
    if (grid != nullptr) fields(out, h5_name, base, *grid);
    out << "   </Grid>\n";
  }
  out << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return out.str();
}

}  // namespace cgc::plumbing
