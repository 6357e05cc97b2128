#include "geosph/core/io/snapshot.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "geosph/core/io/atomic_file.hpp"
#include "h5.hpp"

namespace geosph::io {

namespace fs = std::filesystem;

namespace {

// The Information element that marks a snapshot of a failed state (a stopped run's last).
constexpr const char* failed_tag = "<Information Name=\"state\" Value=\"failed\"/>";

// Dataset holding the explicit 0..n-1 vertex connectivity of the Polyvertex topology.
constexpr const char* connectivity_name = "connectivity";

// How a field of `components` values appears in ParaView. Both XDMF readers of ParaView take a
// "Vector" as exactly 3 and a "Tensor" as exactly 9 components, so 2D vectors and 2x2 tensors
// are stored padded with zeros; anything else goes out unchanged as a "Matrix" (an array of that
// many components, read by the Xdmf3 readers).
struct Layout {
  const char* attribute_type;
  int width;  // values per item in the file
};

Layout layout_of(int components, int dimension) {
  if (components == 1) return {"Scalar", 1};
  if (components == 3) return {"Vector", 3};
  if (components == 9) return {"Tensor", 9};
  if (dimension == 2 && components == 2) return {"Vector", 3};
  if (dimension == 2 && components == 4) return {"Tensor", 9};
  return {"Matrix", components};
}

// Rows of `width` values from rows of 2 (vector -> xy0) or 4 (column-major 2x2 -> the upper-left
// block of a column-major 3x3), the rest exact zeros.
template <class T>
std::vector<T> padded(const T* src, Index n, int components, int width) {
  std::vector<T> out(std::size_t(n) * std::size_t(width), T(0));
  for (std::size_t i = 0; i < std::size_t(n); ++i) {
    const T* s = src + i * std::size_t(components);
    T* d = out.data() + i * std::size_t(width);
    if (components == 2) {
      d[0] = s[0];
      d[1] = s[1];
    } else {  // components == 4, width == 9: (r, c) -> r + 3 c
      d[0] = s[0];
      d[1] = s[1];
      d[3] = s[2];
      d[4] = s[3];
    }
  }
  return out;
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string data_item(const std::string& dims, FieldRef::Type type, const std::string& file,
                      const std::string& dataset) {
  const bool real = type == FieldRef::Type::real;
  return fmt::format(
      R"(<DataItem Dimensions="{}" NumberType="{}" Precision="{}" Format="HDF">{}:/{}</DataItem>)", dims,
      real ? "Float" : "Int", real ? sizeof(Real) : sizeof(Index), xml_escaped(file), dataset);
}

std::string dims_of(Index n, int width) { return width == 1 ? fmt::format("{}", n) : fmt::format("{} {}", n, width); }

}  // namespace

SnapshotSeries::SnapshotSeries(fs::path out_dir, std::string basename, int dimension)
    : dir_(std::move(out_dir)), basename_(std::move(basename)), dimension_(dimension) {
  if (dimension_ != 2 && dimension_ != 3)
    throw std::invalid_argument(fmt::format("snapshot series: dimension {} (must be 2 or 3)", dimension_));
  if (basename_.empty() || basename_.find_first_of("/:") != std::string::npos)
    throw std::invalid_argument(
        fmt::format("snapshot series: basename '{}' must be non-empty, without '/' or ':'", basename_));
  std::error_code ec;
  if (!dir_.empty()) fs::create_directories(dir_, ec);
  if (!ec && !dir_.empty() && !fs::is_directory(dir_)) ec = std::make_error_code(std::errc::not_a_directory);
  if (ec)
    throw std::runtime_error(fmt::format("snapshot series: cannot create output directory '{}': {}",
                                         dir_.string(), ec.message()));
}

SnapshotSeries::SnapshotSeries(fs::path out_dir, int dimension)
    : SnapshotSeries(std::move(out_dir), "particles", dimension) {}

fs::path SnapshotSeries::xdmf_path() const { return dir_ / (basename_ + ".xdmf"); }

fs::path SnapshotSeries::snapshot_path(std::int64_t index) const {
  return dir_ / fmt::format("{}_{:06d}.h5", basename_, index);
}

fs::path SnapshotSeries::write(double time, std::int64_t step, const std::vector<FieldRef>& fields, bool failed) {
  drop_later();
  const std::int64_t index = count();
  const fs::path path = snapshot_path(index);
  const std::string context = fmt::format("snapshot '{}'", path.string());

  detail::check_fields(fields, context);
  const FieldRef* x = nullptr;
  for (const FieldRef& f : fields) {
    if (f.name == "x") x = &f;
    if (f.name == connectivity_name)
      throw std::invalid_argument(fmt::format("{}: the field name '{}' is reserved", context, f.name));
  }
  if (!x) throw std::invalid_argument(fmt::format("{}: no positions (a field named 'x')", context));
  if (x->type != FieldRef::Type::real || x->components != dimension_)
    throw std::invalid_argument(
        fmt::format("{}: 'x' must be Real with {} components (the series' dimension)", context, dimension_));
  for (const FieldRef& f : fields)
    if (f.n != x->n)
      throw std::invalid_argument(fmt::format("{}: field '{}' has {} items, 'x' has {}", context, f.name, f.n, x->n));
  const Index n = x->n;

  // Values per item in the file: positions as they are, other fields by their layout.
  auto width_of = [&](const FieldRef& f) { return &f == x ? dimension_ : layout_of(f.components, dimension_).width; };
  std::uint64_t raw_bytes = std::uint64_t(n) * sizeof(Index);  // connectivity
  for (const FieldRef& f : fields)
    raw_bytes += std::uint64_t(n) * std::uint64_t(width_of(f)) *
                 (f.type == FieldRef::Type::real ? sizeof(Real) : sizeof(Index));

  h5::QuietErrors quiet;
  write_atomically(path, [&](const fs::path& partial) {
    h5::WriteFile file(partial);
    file.reserve(h5::file_size_estimate(raw_bytes, fields.size() + 1));
    h5::write_attribute(file, "format", std::string("geosph-snapshot"));
    h5::write_attribute(file, "format_version", 1);
    h5::write_attribute(file, "time", time);
    h5::write_attribute(file, "step", step);
    h5::write_attribute(file, "index", index);
    h5::write_attribute(file, "dimension", dimension_);

    std::vector<Index> ids(static_cast<std::size_t>(n));
    std::iota(ids.begin(), ids.end(), Index(0));
    h5::write_dataset(file, connectivity_name, h5::index_type(), hsize_t(n), 1, 1, ids.data());

    for (const FieldRef& f : fields) {
      const int width = width_of(f);
      const hid_t type = h5::type_of(f.type);
      if (width == f.components) {
        h5::write_dataset(file, f.name, type, hsize_t(n), width, f.components, f.data);
      } else if (f.type == FieldRef::Type::real) {
        const auto buf = padded(static_cast<const Real*>(f.data), n, f.components, width);
        h5::write_dataset(file, f.name, type, hsize_t(n), width, f.components, buf.data());
      } else {
        const auto buf = padded(static_cast<const Index*>(f.data), n, f.components, width);
        h5::write_dataset(file, f.name, type, hsize_t(n), width, f.components, buf.data());
      }
    }
    file.close(fmt::format("cannot close '{}'", partial.string()));
  });

  // The XDMF entry of this snapshot; paths are relative to the XDMF file's directory.
  const std::string file = path.filename().string();
  std::string grid = fmt::format(
      "      <Grid Name=\"{}_{:06d}\" GridType=\"Uniform\">\n"
      "        <Time Value=\"{:.17g}\"/>\n"
      "        <Information Name=\"step\" Value=\"{}\"/>\n{}"
      "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n"
      "          {}\n"
      "        </Topology>\n"
      "        <Geometry GeometryType=\"{}\">\n"
      "          {}\n"
      "        </Geometry>\n",
      xml_escaped(basename_), index, time, step, failed ? std::string("        ") + failed_tag + "\n" : std::string(), n,
      data_item(dims_of(n, 1), FieldRef::Type::index, file, connectivity_name), dimension_ == 2 ? "XY" : "XYZ",
      data_item(dims_of(n, dimension_), FieldRef::Type::real, file, "x"));
  for (const FieldRef& f : fields) {
    if (&f == x) continue;
    const Layout l = layout_of(f.components, dimension_);
    grid += fmt::format(
        "        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n"
        "          {}\n"
        "        </Attribute>\n",
        f.name, l.attribute_type, data_item(dims_of(n, l.width), f.type, file, f.name));
  }
  grid += "      </Grid>\n";

  grids_.push_back(std::move(grid));
  try {
    write_text_atomically(xdmf_path(), xdmf_text());
  } catch (...) {
    grids_.pop_back();  // the XDMF file on disk still lists the earlier snapshots only
    throw;
  }
  return path;
}

std::int64_t SnapshotSeries::continue_after(std::int64_t step) {
  if (!grids_.empty()) throw std::logic_error("snapshot series: continue_after() after write()");
  const fs::path xdmf = xdmf_path();
  std::error_code ec;
  if (!fs::exists(xdmf, ec)) return -1;
  std::string text;
  {
    std::FILE* f = std::fopen(xdmf.c_str(), "rb");
    if (!f) throw std::runtime_error(fmt::format("snapshot series: cannot read '{}'", xdmf.string()));
    char buf[65536];
    for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, got);
    std::fclose(f);
  }
  // The <Grid> elements write() made, one per snapshot, in index order (the format is ours: a
  // block from its opening line to its closing line, with the step as an Information element).
  const std::string open = "      <Grid Name=\"" + xml_escaped(basename_) + "_";
  const std::string close = "      </Grid>\n";
  const std::string step_key = "<Information Name=\"step\" Value=\"";
  std::int64_t last = -1;
  listed_ = 0;
  bool keeping = true;
  for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at)) {
    const std::size_t end = text.find(close, at);
    const std::size_t sk = text.find(step_key, at);
    if (end == std::string::npos || sk == std::string::npos || sk > end)
      throw std::runtime_error(fmt::format("snapshot series: '{}' is not a series geosph wrote (grid {} is incomplete)",
                                           xdmf.string(), listed_));
    const std::string block = text.substr(at, end + close.size() - at);
    const std::int64_t index = std::strtoll(text.c_str() + at + open.size(), nullptr, 10);
    const std::int64_t s = std::strtoll(text.c_str() + sk + step_key.size(), nullptr, 10);
    at = end + close.size();
    if (index != listed_)
      throw std::runtime_error(fmt::format("snapshot series: '{}' lists snapshot {} where {} belongs", xdmf.string(),
                                           index, listed_));
    ++listed_;
    // Kept: the snapshots up to `step`, in increasing steps, up to the first failure snapshot
    // (the partly advanced state a stopped run leaves, tagged by write()).
    if (!keeping || s > step || s <= last || block.find(failed_tag) != std::string::npos) {
      keeping = false;
      continue;
    }
    if (!fs::exists(snapshot_path(index), ec))
      throw std::runtime_error(fmt::format("snapshot series: '{}' lists '{}', which is missing: the series cannot be "
                                           "continued in place", xdmf.string(), snapshot_path(index).string()));
    grids_.push_back(block);
    last = s;
  }
  continuing_ = true;
  return last;
}

void SnapshotSeries::drop_later() {
  if (!continuing_) return;
  continuing_ = false;
  // The earlier run's snapshots past the kept ones (its output beyond the checkpoint), up to the
  // last it listed and any written after that.
  std::error_code ec;
  for (std::int64_t k = count(); k < listed_ || fs::exists(snapshot_path(k), ec); ++k) fs::remove(snapshot_path(k), ec);
  write_text_atomically(xdmf_path(), xdmf_text());
}

std::string SnapshotSeries::xdmf_text() const {
  // Rewritten whole each time (cost linear in the number of snapshots, a few hundred bytes
  // each): a reader never sees a half-appended file, and a killed run leaves a valid series.
  std::string text =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
      "  <Domain>\n";
  text += fmt::format("    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
                      xml_escaped(basename_));
  for (const std::string& g : grids_) text += g;
  text +=
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  return text;
}

}  // namespace geosph::io
