#include "segdem/io/xdmf.hpp"

#include "segdem/io/snapshot.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace segdem {

namespace {

// One array of a grid as XDMF describes it.
struct Array {
  const char* name;
  const char* kind;        // "Scalar" / "Vector"; the geometry is "position"
  const char* number_type; // "Float" / "Int"
  int precision;           // bytes
  int cols;                // 1 or 3
  bool per_frame;          // merged layout: a time series (value[T][N]...) or a per-id table
};

Array array_of(const SnapshotColumn& c) {
  return {c.name.c_str(),
          c.components == 3 ? "Vector" : "Scalar",
          c.type == ElementType::Float64 ? "Float" : "Int",
          int(element_bytes(c.type)),
          c.components,
          !c.per_particle};
}

// The geometry (position) and the attributes: every column written to every snapshot except the
// geometry and the writer's owner_rank.
struct Layout {
  Array position;
  std::vector<Array> attributes;
};

const Layout& layout() {
  static const Layout l = [] {
    Layout out{};
    for (const SnapshotColumn& c : snapshot_columns()) {
      if (c.name == "position")
        out.position = array_of(c);
      else if (!c.forces_only && c.name != "owner_rank")
        out.attributes.push_back(array_of(c));
    }
    return out;
  }();
  return l;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += c;
    }
  }
  return out;
}

std::string number(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", t);
  return buf;
}

std::string dims(std::int64_t n, int cols) {
  return std::to_string(n) + (cols == 3 ? " 3" : "");
}

std::string type_attrs(const Array& a) {
  return "NumberType=\"" + std::string(a.number_type) + "\" Precision=\"" +
         std::to_string(a.precision) + "\"";
}

// A plain reference to a whole dataset of the snapshot layout ([N] or [N,3]).
void plain_item(std::ostream& os, const std::string& pad, const std::string& file, const Array& a,
                const std::string& dataset, std::int64_t n) {
  os << pad << "<DataItem Dimensions=\"" << dims(n, a.cols) << "\" " << type_attrs(a)
     << " Format=\"HDF\">" << escape(file) << ":" << dataset << "</DataItem>\n";
}

// Row `row` of a time series value[T][N](x3), as an XDMF HyperSlab (start, stride, count).
void slab_item(std::ostream& os, const std::string& pad, const std::string& file, const Array& a,
               const std::string& dataset, std::int64_t row, std::int64_t frames, std::int64_t n) {
  const int rank = a.cols == 3 ? 3 : 2;
  const std::string n3 = a.cols == 3 ? " 3" : "";
  const std::string zero = a.cols == 3 ? " 0" : "", one = a.cols == 3 ? " 1" : "";
  os << pad << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << dims(n, a.cols) << "\" "
     << type_attrs(a) << ">\n";
  os << pad << "  <DataItem Dimensions=\"3 " << rank << "\" NumberType=\"Int\" Format=\"XML\">"
     << row << " 0" << zero << "  1 1" << one << "  1 " << n << n3 << "</DataItem>\n";
  os << pad << "  <DataItem Dimensions=\"" << frames << " " << n << n3 << "\" " << type_attrs(a)
     << " Format=\"HDF\">" << escape(file) << ":" << dataset << "</DataItem>\n";
  os << pad << "</DataItem>\n";
}

// One Uniform grid. row < 0: snapshot layout; otherwise row `row` of a merged trajectory.
void grid(std::ostream& os, std::size_t index, const std::string& file, double time, std::int64_t n,
          std::int64_t row, std::int64_t frames) {
  auto item = [&](const std::string& pad, const Array& a) {
    const std::string base = "/particles/all/" + std::string(a.name);
    if (row < 0)
      plain_item(os, pad, file, a, base, n);
    else if (a.per_frame)
      slab_item(os, pad, file, a, base + "/value", row, frames, n);
    else
      plain_item(os, pad, file, a, base, n);
  };
  os << "      <Grid Name=\"frame" << index << "\" GridType=\"Uniform\">\n";
  os << "        <Time Value=\"" << number(time) << "\"/>\n";
  os << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
     << "\" NodesPerElement=\"1\"/>\n";
  os << "        <Geometry GeometryType=\"XYZ\">\n";
  item("          ", layout().position);
  os << "        </Geometry>\n";
  for (const Array& a : layout().attributes) {
    os << "        <Attribute Name=\"" << a.name << "\" AttributeType=\"" << a.kind
       << "\" Center=\"Node\">\n";
    item("          ", a);
    os << "        </Attribute>\n";
  }
  os << "      </Grid>\n";
}

std::string header() {
  return "<?xml version=\"1.0\" ?>\n"
         "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
         "<Xdmf Version=\"2.0\">\n"
         "  <Domain>\n"
         "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
}

const char* kFooter = "    </Grid>\n  </Domain>\n</Xdmf>\n";

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write XDMF file '" + tmp + "'");
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write XDMF file '" + tmp + "' (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

} // namespace

void write_xdmf_series(const std::string& xdmf_path, const std::vector<XdmfFrame>& frames) {
  std::ostringstream os;
  os << header();
  std::size_t index = 0;
  for (const XdmfFrame& f : frames)
    if (f.n > 0) grid(os, index++, f.h5_file, f.time, f.n, -1, 0);
  os << kFooter;
  write_atomically(xdmf_path, os.str());
}

void write_xdmf_trajectory(const std::string& xdmf_path, const XdmfTrajectory& run) {
  std::ostringstream os;
  os << header();
  const auto frames = static_cast<std::int64_t>(run.times.size());
  if (run.n_max > 0)
    for (std::int64_t t = 0; t < frames; ++t)
      grid(os, std::size_t(t), run.h5_file, run.times[std::size_t(t)], run.n_max, t, frames);
  os << kFooter;
  write_atomically(xdmf_path, os.str());
}

} // namespace segdem
