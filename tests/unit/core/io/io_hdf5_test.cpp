// Snapshots (HDF5 + XDMF) and checkpoints, read back independently through the HDF5 C API.
#include <hdf5.h>
#define XXH_INLINE_ALL
#include <xxhash.h>
#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "geosph_test/temp_dir.hpp"

#include "geosph/core/io/atomic_file.hpp"
#include "geosph/core/io/checkpoint.hpp"
#include "geosph/core/io/snapshot.hpp"

// White-box: the private HDF5 helpers, for the failure path that the public writers' space
// reservation normally keeps out of reach.
#include "../../../../core/src/io/h5.hpp"

using namespace geosph;
using namespace geosph::io;
namespace fs = std::filesystem;

namespace {

// ---- fixtures -----------------------------------------------------------------------------------

// A fresh directory per test, removed afterwards.
using geosph_test::TempDir;

// Lowers the file size limit so that writes fail with EFBIG, as on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit lim = old_;
    lim.rlim_cur = std::min<rlim_t>(bytes, old_.rlim_max);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;  // else SIGXFSZ kills the test instead of write() failing
    sigaction(SIGXFSZ, &ignore, &old_action_);
    setrlimit(RLIMIT_FSIZE, &lim);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    sigaction(SIGXFSZ, &old_action_, nullptr);
  }

 private:
  rlimit old_{};
  struct sigaction old_action_ {};
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Random bit patterns, so every Real (NaN payloads, -0, denormals) must survive bit for bit;
// a few special values first.
std::vector<Real> random_reals(std::size_t count, std::uint64_t seed) {
  using Bits = std::conditional_t<sizeof(Real) == 8, std::uint64_t, std::uint32_t>;
  std::mt19937_64 rng(seed);
  std::vector<Real> v(count);
  const Real specials[] = {Real(0), -Real(0), std::numeric_limits<Real>::infinity(),
                           -std::numeric_limits<Real>::infinity(), std::numeric_limits<Real>::quiet_NaN(),
                           std::numeric_limits<Real>::denorm_min(), Real(1) / Real(3)};
  for (std::size_t i = 0; i < count; ++i) {
    if (i < std::size(specials)) {
      v[i] = specials[i];
    } else {
      const Bits b = static_cast<Bits>(rng());
      std::memcpy(&v[i], &b, sizeof(Real));
    }
  }
  return v;
}

std::vector<Index> random_indices(std::size_t count, std::uint64_t seed) {
  std::mt19937 rng{std::uint32_t(seed)};
  std::vector<Index> v(count);
  for (auto& x : v) x = Index(rng());
  return v;
}

bool same_bits(const void* a, const void* b, std::size_t bytes) { return bytes == 0 || std::memcmp(a, b, bytes) == 0; }

// ---- independent HDF5 reading ---------------------------------------------------------------------

struct Stored {
  std::vector<hsize_t> dims;
  H5T_class_t cls = H5T_NO_CLASS;
  std::size_t size = 0;  // bytes per element
  std::vector<unsigned char> bytes;

  template <class T>
  T at(std::size_t i) const {
    T v;
    std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
    return v;
  }
};

bool dataset_exists(const fs::path& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  const bool ok = H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0;
  H5Fclose(f);
  return ok;
}

Stored read_stored(const fs::path& file, const std::string& name) {
  Stored s;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << file << ":" << name;
  const hid_t space = H5Dget_space(d);
  s.dims.resize(std::size_t(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, s.dims.data(), nullptr);
  const hid_t type = H5Dget_type(d);
  const hid_t native = H5Tget_native_type(type, H5T_DIR_ASCEND);
  s.cls = H5Tget_class(type);
  s.size = H5Tget_size(type);
  std::size_t count = 1;
  for (hsize_t x : s.dims) count *= std::size_t(x);
  s.bytes.resize(count * s.size);
  if (count > 0) {
    EXPECT_GE(H5Dread(d, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.bytes.data()), 0);
  }
  H5Tclose(native);
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return s;
}

// Scalar attribute of the object at `object` ("/" or a dataset path).
template <class T>
T read_attr(const fs::path& file, const std::string& object, const std::string& name) {
  const hid_t mem = std::is_same_v<T, double>         ? H5T_NATIVE_DOUBLE
                    : std::is_same_v<T, std::int64_t> ? H5T_NATIVE_INT64
                                                      : H5T_NATIVE_INT;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t a = H5Aopen_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << file << ":" << object << "@" << name;
  T v{};
  H5Aread(a, mem, &v);
  H5Aclose(a);
  H5Fclose(f);
  return v;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- a very small XML reader (elements, attributes, text), enough for schema-level checks ----------

struct Xml {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;
  std::vector<Xml> children;

  std::vector<const Xml*> all(const std::string& n) const {
    std::vector<const Xml*> out;
    for (const auto& c : children)
      if (c.name == n) out.push_back(&c);
    return out;
  }
  const Xml& one(const std::string& n) const {
    auto v = all(n);
    if (v.size() != 1) throw std::runtime_error("expected one <" + n + "> in <" + name + ">");
    return *v[0];
  }
};

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Throws on any structural problem (unbalanced or mismatched tags, bad attribute syntax).
Xml parse_xml(const std::string& s) {
  Xml root;
  root.name = "#document";
  std::vector<Xml*> stack{&root};
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t lt = s.find('<', i);
    if (lt == std::string::npos) {
      stack.back()->text += s.substr(i);
      break;
    }
    stack.back()->text += s.substr(i, lt - i);
    const std::size_t gt = s.find('>', lt);
    if (gt == std::string::npos) throw std::runtime_error("unterminated tag");
    std::string tag = s.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (tag.empty()) throw std::runtime_error("empty tag");
    if (tag[0] == '?' || tag[0] == '!') continue;  // declaration, doctype, comment
    if (tag[0] == '/') {
      if (stack.size() < 2 || stack.back()->name != trimmed(tag.substr(1)))
        throw std::runtime_error("mismatched </" + tag.substr(1) + ">");
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    Xml e;
    std::size_t p = tag.find_first_of(" \t\r\n");
    e.name = tag.substr(0, p);
    while (p != std::string::npos) {
      p = tag.find_first_not_of(" \t\r\n", p);
      if (p == std::string::npos) break;
      const std::size_t eq = tag.find('=', p);
      if (eq == std::string::npos || eq + 1 >= tag.size() || tag[eq + 1] != '"')
        throw std::runtime_error("bad attribute in <" + e.name + ">");
      const std::size_t close = tag.find('"', eq + 2);
      if (close == std::string::npos) throw std::runtime_error("unterminated attribute in <" + e.name + ">");
      e.attrs[trimmed(tag.substr(p, eq - p))] = tag.substr(eq + 2, close - eq - 2);
      p = close + 1;
    }
    stack.back()->children.push_back(std::move(e));
    if (!self_closing) stack.push_back(&stack.back()->children.back());
  }
  if (stack.size() != 1) throw std::runtime_error("unclosed <" + stack.back()->name + ">");
  return root;
}

std::vector<hsize_t> parse_dims(const std::string& s) {
  std::vector<hsize_t> d;
  std::istringstream in(s);
  for (hsize_t x; in >> x;) d.push_back(x);
  return d;
}

// A DataItem must point at an existing dataset whose shape and type it states correctly.
void check_data_item(const Xml& item, const fs::path& dir) {
  EXPECT_EQ(item.attrs.at("Format"), "HDF");
  const std::string ref = trimmed(item.text);
  const auto colon = ref.find(':');
  ASSERT_NE(colon, std::string::npos) << ref;
  const fs::path file = dir / ref.substr(0, colon);
  const std::string dataset = ref.substr(colon + 1);
  ASSERT_TRUE(fs::exists(file)) << ref;
  ASSERT_TRUE(dataset_exists(file, dataset)) << ref;
  const Stored s = read_stored(file, dataset);
  EXPECT_EQ(parse_dims(item.attrs.at("Dimensions")), s.dims) << ref;
  const std::string number_type = item.attrs.at("NumberType");
  EXPECT_EQ(number_type, s.cls == H5T_FLOAT ? "Float" : "Int") << ref;
  EXPECT_EQ(std::stoul(item.attrs.at("Precision")), s.size) << ref;
}

// ---- snapshot fields ------------------------------------------------------------------------------

struct Fields2D {
  static constexpr Index n = 257;
  std::vector<Real> x = random_reals(2 * n, 1), rho = random_reals(n, 2), v = random_reals(2 * n, 3),
                    sigma = random_reals(4 * n, 4), five = random_reals(5 * n, 5);
  std::vector<Index> id = random_indices(n, 6), pair = random_indices(2 * n, 7);

  std::vector<FieldRef> refs() const {
    return {real_field("x", x.data(), n, 2),       real_field("rho", rho.data(), n),
            real_field("v", v.data(), n, 2),       real_field("sigma", sigma.data(), n, 4),
            real_field("five", five.data(), n, 5), index_field("id", id.data(), n),
            index_field("pair", pair.data(), n, 2)};
  }
};

// `stored` holds rows of `width` values; the first `components` map to `original` through `map`
// (stored column of each original component), all other columns are exact zeros.
template <class T>
void expect_padded(const Stored& stored, const std::vector<T>& original, Index n, int components, int width,
                   const std::vector<int>& map, const std::string& what) {
  ASSERT_EQ(stored.dims, (std::vector<hsize_t>{hsize_t(n), hsize_t(width)})) << what;
  ASSERT_EQ(stored.size, sizeof(T)) << what;
  for (Index i = 0; i < n; ++i) {
    std::vector<bool> used(std::size_t(width), false);
    for (int c = 0; c < components; ++c) {
      const T got = stored.at<T>(std::size_t(i) * width + map[c]);
      ASSERT_TRUE(same_bits(&got, &original[std::size_t(i) * components + c], sizeof(T)))
          << what << " item " << i << " component " << c;
      used[std::size_t(map[c])] = true;
    }
    for (int w = 0; w < width; ++w) {
      if (used[std::size_t(w)]) continue;
      const T got = stored.at<T>(std::size_t(i) * width + w);
      const T zero = T(0);
      ASSERT_TRUE(same_bits(&got, &zero, sizeof(T))) << what << " padding " << w << " of item " << i;
    }
  }
}

}  // namespace

TEST(IoSnapshot, TwoDimensionalFieldsRoundTripBitExactly) {
  TempDir tmp;
  const Fields2D f;
  SnapshotSeries series(tmp.path(), "run", 2);
  EXPECT_EQ(series.count(), 0);
  const fs::path p0 = series.write(0.0, 0, f.refs());
  const fs::path p1 = series.write(0.125, 40, f.refs());
  EXPECT_EQ(p0.filename(), "run_000000.h5");
  EXPECT_EQ(p1.filename(), "run_000001.h5");
  EXPECT_EQ(series.count(), 2);
  EXPECT_FALSE(fs::exists(partial_path(p1)));
  const Index n = Fields2D::n;

  EXPECT_EQ(read_attr<double>(p1, "/", "time"), 0.125);
  EXPECT_EQ(read_attr<std::int64_t>(p1, "/", "step"), 40);
  EXPECT_EQ(read_attr<std::int64_t>(p1, "/", "index"), 1);
  EXPECT_EQ(read_attr<int>(p1, "/", "dimension"), 2);

  // Unpadded: positions, scalars, index scalars and the 5-component "Matrix" field.
  const Stored x = read_stored(p1, "x");
  EXPECT_EQ(x.dims, (std::vector<hsize_t>{hsize_t(n), 2}));
  EXPECT_EQ(x.cls, H5T_FLOAT);
  EXPECT_EQ(x.size, sizeof(Real));
  EXPECT_TRUE(same_bits(x.bytes.data(), f.x.data(), f.x.size() * sizeof(Real)));
  const Stored rho = read_stored(p1, "rho");
  EXPECT_EQ(rho.dims, (std::vector<hsize_t>{hsize_t(n)}));
  EXPECT_TRUE(same_bits(rho.bytes.data(), f.rho.data(), f.rho.size() * sizeof(Real)));
  const Stored five = read_stored(p1, "five");
  EXPECT_EQ(five.dims, (std::vector<hsize_t>{hsize_t(n), 5}));
  EXPECT_TRUE(same_bits(five.bytes.data(), f.five.data(), f.five.size() * sizeof(Real)));
  const Stored id = read_stored(p1, "id");
  EXPECT_EQ(id.cls, H5T_INTEGER);
  EXPECT_EQ(id.size, 4u);
  EXPECT_TRUE(same_bits(id.bytes.data(), f.id.data(), f.id.size() * sizeof(Index)));

  // Padded for ParaView: 2D vectors to xy0, 2x2 tensors into the upper-left of a 3x3.
  expect_padded(read_stored(p1, "v"), f.v, n, 2, 3, {0, 1}, "v");
  expect_padded(read_stored(p1, "pair"), f.pair, n, 2, 3, {0, 1}, "pair");
  expect_padded(read_stored(p1, "sigma"), f.sigma, n, 4, 9, {0, 1, 3, 4}, "sigma");
  EXPECT_EQ(read_attr<int>(p1, "/v", "components"), 2);
  EXPECT_EQ(read_attr<int>(p1, "/sigma", "components"), 4);
  EXPECT_EQ(read_attr<int>(p1, "/rho", "components"), 1);

  // The first snapshot is untouched by the second.
  EXPECT_EQ(read_attr<double>(p0, "/", "time"), 0.0);
  EXPECT_EQ(read_attr<std::int64_t>(p0, "/", "step"), 0);
}

TEST(IoSnapshot, ThreeDimensionalFieldsRoundTripBitExactly) {
  TempDir tmp;
  const Index n = 100;
  const auto x = random_reals(3 * n, 11), v = random_reals(3 * n, 12), sigma = random_reals(9 * n, 13),
             p = random_reals(n, 14), two = random_reals(2 * n, 15);
  const auto id = random_indices(n, 16);
  // Eigen-typed input goes through make_field.
  std::vector<Mat3> tensors{std::size_t(n)};
  for (Index i = 0; i < n; ++i) tensors[std::size_t(i)] = Eigen::Map<const Mat3>(sigma.data() + 9 * i);

  SnapshotSeries series(tmp.path(), 3);
  const fs::path path =
      series.write(2.5, 7,
                   {real_field("x", x.data(), n, 3), real_field("v", v.data(), n, 3),
                    make_field("sigma", tensors.data(), n), real_field("p", p.data(), n),
                    real_field("two", two.data(), n, 2), index_field("id", id.data(), n)});
  EXPECT_EQ(path.filename(), "particles_000000.h5");
  EXPECT_EQ(read_attr<double>(path, "/", "time"), 2.5);
  EXPECT_EQ(read_attr<std::int64_t>(path, "/", "step"), 7);

  struct Expect {
    const char* name;
    const void* data;
    std::size_t bytes;
    std::vector<hsize_t> dims;
  };
  const Expect expected[] = {
      {"x", x.data(), x.size() * sizeof(Real), {hsize_t(n), 3}},
      {"v", v.data(), v.size() * sizeof(Real), {hsize_t(n), 3}},
      {"sigma", sigma.data(), sigma.size() * sizeof(Real), {hsize_t(n), 9}},
      {"p", p.data(), p.size() * sizeof(Real), {hsize_t(n)}},
      {"two", two.data(), two.size() * sizeof(Real), {hsize_t(n), 2}},  // a "Matrix": not padded in 3D
      {"id", id.data(), id.size() * sizeof(Index), {hsize_t(n)}},
  };
  for (const auto& e : expected) {
    const Stored s = read_stored(path, e.name);
    EXPECT_EQ(s.dims, e.dims) << e.name;
    ASSERT_EQ(s.bytes.size(), e.bytes) << e.name;
    EXPECT_TRUE(same_bits(s.bytes.data(), e.data, e.bytes)) << e.name;
  }
  // Connectivity of the Polyvertex topology: 0..n-1.
  const Stored conn = read_stored(path, "connectivity");
  ASSERT_EQ(conn.dims, (std::vector<hsize_t>{hsize_t(n)}));
  for (Index i = 0; i < n; ++i) ASSERT_EQ(conn.at<std::int32_t>(std::size_t(i)), i);
}

TEST(IoSnapshot, XdmfDescribesEverySnapshot) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";  // created by the series
  SnapshotSeries series(dir, "particles", 2);
  const std::vector<Index> sizes = {5, 17, 3};
  const std::vector<double> times = {0.0, 0.1, 0.1 + 0.2};  // the last needs all 17 digits
  for (std::size_t s = 0; s < sizes.size(); ++s) {
    const Index n = sizes[s];
    const auto x = random_reals(2 * std::size_t(n), 20 + s), v = random_reals(2 * std::size_t(n), 30 + s),
               t = random_reals(4 * std::size_t(n), 40 + s), q = random_reals(std::size_t(n), 50 + s);
    const auto id = random_indices(std::size_t(n), 60 + s);
    series.write(times[s], std::int64_t(100 * s),
                 {real_field("x", x.data(), n, 2), real_field("q", q.data(), n), real_field("v", v.data(), n, 2),
                  real_field("t", t.data(), n, 4), index_field("id", id.data(), n)});
  }
  ASSERT_TRUE(fs::exists(series.xdmf_path()));
  EXPECT_EQ(series.xdmf_path(), dir / "particles.xdmf");
  EXPECT_FALSE(fs::exists(partial_path(series.xdmf_path())));

  const Xml doc = parse_xml(slurp(series.xdmf_path()));
  const Xml& xdmf = doc.one("Xdmf");
  EXPECT_EQ(xdmf.attrs.at("Version"), "3.0");
  const Xml& collection = xdmf.one("Domain").one("Grid");
  EXPECT_EQ(collection.attrs.at("GridType"), "Collection");
  EXPECT_EQ(collection.attrs.at("CollectionType"), "Temporal");
  const auto grids = collection.all("Grid");
  ASSERT_EQ(grids.size(), sizes.size());

  for (std::size_t s = 0; s < grids.size(); ++s) {
    const Xml& g = *grids[s];
    SCOPED_TRACE("grid " + std::to_string(s));
    EXPECT_EQ(g.attrs.at("GridType"), "Uniform");
    EXPECT_EQ(std::stod(g.one("Time").attrs.at("Value")), times[s]);  // 17 digits: exact
    EXPECT_EQ(g.one("Information").attrs.at("Value"), std::to_string(100 * s));

    const Xml& topo = g.one("Topology");
    EXPECT_EQ(topo.attrs.at("TopologyType"), "Polyvertex");
    EXPECT_EQ(topo.attrs.at("NumberOfElements"), std::to_string(sizes[s]));
    EXPECT_EQ(topo.attrs.at("NodesPerElement"), "1");
    check_data_item(topo.one("DataItem"), dir);

    const Xml& geo = g.one("Geometry");
    EXPECT_EQ(geo.attrs.at("GeometryType"), "XY");
    const Xml& gx = geo.one("DataItem");
    EXPECT_EQ(parse_dims(gx.attrs.at("Dimensions")), (std::vector<hsize_t>{hsize_t(sizes[s]), 2}));
    check_data_item(gx, dir);
    EXPECT_NE(trimmed(gx.text).find(fmt::format("particles_{:06d}.h5:/x", s)), std::string::npos);

    std::map<std::string, std::string> type_of;
    for (const Xml* a : g.all("Attribute")) {
      EXPECT_EQ(a->attrs.at("Center"), "Node");
      type_of[a->attrs.at("Name")] = a->attrs.at("AttributeType");
      const Xml& item = a->one("DataItem");
      check_data_item(item, dir);
      // What ParaView's readers require of each attribute type.
      const auto dims = parse_dims(item.attrs.at("Dimensions"));
      ASSERT_FALSE(dims.empty());
      EXPECT_EQ(dims[0], hsize_t(sizes[s]));
      const hsize_t width = dims.size() == 1 ? 1 : dims[1];
      const std::string type = a->attrs.at("AttributeType");
      if (type == "Scalar") {
        EXPECT_EQ(dims.size(), 1u);
      } else if (type == "Vector") {
        EXPECT_EQ(width, 3u);
      } else if (type == "Tensor") {
        EXPECT_EQ(width, 9u);
      }
    }
    EXPECT_EQ(type_of, (std::map<std::string, std::string>{
                           {"q", "Scalar"}, {"v", "Vector"}, {"t", "Tensor"}, {"id", "Scalar"}}));
  }
}

// A run resumed in place continues the series: the snapshots up to the resume step stay with
// their indices, later ones are removed, the next write takes the next index and the XDMF file
// lists exactly the kept and the new snapshots.
TEST(IoSnapshot, ContinueAfterKeepsTheSnapshotsUpToTheStep) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  const Index n = 4;
  const auto x = random_reals(2 * std::size_t(n), 7);
  auto write_series = [&](SnapshotSeries& s, std::int64_t from, std::int64_t to) {
    for (std::int64_t step = from; step <= to; step += 10) s.write(0.1 * double(step), step, {real_field("x", x.data(), n, 2)});
  };
  {
    SnapshotSeries first(dir, 2);
    write_series(first, 0, 40);  // indices 0-4 at steps 0-40
  }
  SnapshotSeries again(dir, 2);
  EXPECT_EQ(again.continue_after(25), 20);
  EXPECT_EQ(again.count(), 3);
  // Nothing changed yet (the caller may still refuse the resume).
  EXPECT_TRUE(fs::exists(again.snapshot_path(4)));
  EXPECT_EQ(parse_xml(slurp(again.xdmf_path())).one("Xdmf").one("Domain").one("Grid").all("Grid").size(), 5u);
  write_series(again, 30, 30);  // the first write drops the later snapshots
  EXPECT_TRUE(fs::exists(again.snapshot_path(2)));
  EXPECT_TRUE(fs::exists(again.snapshot_path(3)));
  EXPECT_FALSE(fs::exists(again.snapshot_path(4)));
  const Xml doc = parse_xml(slurp(again.xdmf_path()));
  const auto grids = doc.one("Xdmf").one("Domain").one("Grid").all("Grid");
  ASSERT_EQ(grids.size(), 4u);
  EXPECT_EQ(grids[3]->attrs.at("Name"), "particles_000003");
  EXPECT_EQ(grids[2]->attrs.at("Name"), "particles_000002");
  // A stopped run's failure snapshot (tagged, its step not advanced) is never kept: the series
  // continues from the last clean one.
  {
    SnapshotSeries stopped(tmp.path() / "stopped", 2);
    write_series(stopped, 0, 20);
    stopped.write(2.0, 20, {real_field("x", x.data(), n, 2)}, /*failed=*/true);
  }
  SnapshotSeries after(tmp.path() / "stopped", 2);
  EXPECT_EQ(after.continue_after(20), 20);
  EXPECT_EQ(after.count(), 3);
  EXPECT_TRUE(fs::exists(after.snapshot_path(3)));  // removed only once the resume goes ahead
  after.drop_later();
  EXPECT_FALSE(fs::exists(after.snapshot_path(3)));
  // No series in a directory: nothing kept, nothing removed.
  SnapshotSeries none(tmp.path() / "empty", 2);
  EXPECT_EQ(none.continue_after(100), -1);
  EXPECT_EQ(none.count(), 0);
}

TEST(IoSnapshot, RejectsBadFieldsWithoutWritingAnything) {
  TempDir tmp;
  SnapshotSeries series(tmp.path(), 2);
  const Index n = 4;
  const auto x = random_reals(2 * n, 1), x3 = random_reals(3 * n, 2), p = random_reals(n + 1, 3);
  const std::vector<std::vector<FieldRef>> bad = {
      {real_field("p", p.data(), n)},                                           // no positions
      {real_field("x", x3.data(), n, 3)},                                       // 3D positions in 2D
      {real_field("x", x.data(), n, 2), real_field("p", p.data(), n + 1)},      // sizes differ
      {real_field("x", x.data(), n, 2), real_field("p", p.data(), n), real_field("p", p.data(), n)},
      {real_field("x", x.data(), n, 2), real_field("a/b", p.data(), n)},        // not a plain name
      {real_field("x", x.data(), n, 2), real_field("connectivity", p.data(), n)},  // reserved
      {real_field("x", x.data(), n, 2), real_field("p", nullptr, n)},           // no data
  };
  for (std::size_t i = 0; i < bad.size(); ++i)
    EXPECT_THROW(series.write(0.0, 0, bad[i]), std::invalid_argument) << "case " << i;
  EXPECT_EQ(series.count(), 0);
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  EXPECT_THROW(SnapshotSeries(tmp.path(), 4), std::invalid_argument);
  EXPECT_THROW(SnapshotSeries(tmp.path(), "a/b", 2), std::invalid_argument);
}

TEST(IoSnapshot, FailedWriteLeavesTheSeriesAsItWas) {
  TempDir tmp;
  SnapshotSeries series(tmp.path(), 2);
  const Index n = 8;
  const auto x = random_reals(2 * n, 1);
  series.write(0.0, 0, {real_field("x", x.data(), n, 2)});
  const std::string xdmf_before = slurp(series.xdmf_path());

  // Something that is not a file sits where snapshot 1 goes: the rename onto it must fail.
  const fs::path blocker = series.snapshot_path(1);
  fs::create_directories(blocker / "occupied");
  try {
    series.write(1.0, 10, {real_field("x", x.data(), n, 2)});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), blocker.string())) << e.what();
  }
  EXPECT_FALSE(fs::exists(partial_path(blocker)));
  EXPECT_EQ(series.count(), 1);
  EXPECT_EQ(slurp(series.xdmf_path()), xdmf_before);

  // Once the obstacle is gone the same index is written.
  fs::remove_all(blocker);
  EXPECT_EQ(series.write(1.0, 10, {real_field("x", x.data(), n, 2)}), blocker);
  EXPECT_EQ(series.count(), 2);
}

TEST(IoSnapshot, OutputDirectoryThatCannotBeCreatedIsAnError) {
  TempDir tmp;
  const fs::path file = tmp.path() / "plain_file";
  std::ofstream(file) << "x";
  try {
    SnapshotSeries series(file / "out", 3);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), (file / "out").string())) << e.what();
  }
}

TEST(IoSnapshot, DiskFullIsAnErrorAndLeavesNoFile) {
  TempDir tmp;
  SnapshotSeries series(tmp.path(), 3);
  const Index n = 100000;  // 2.4 MB of positions: far past the limit below
  const auto x = random_reals(3 * std::size_t(n), 1);
  const fs::path path = series.snapshot_path(0);
  {
    FileSizeLimit limit(64 * 1024);
    try {
      series.write(0.0, 0, {real_field("x", x.data(), n, 3)});
      FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
      EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_FALSE(fs::exists(partial_path(path)));
    EXPECT_FALSE(fs::exists(series.xdmf_path()));
    EXPECT_EQ(series.count(), 0);
  }
  // With space again, the same snapshot is written (nothing of the failure lingers in HDF5).
  EXPECT_EQ(series.write(0.0, 0, {real_field("x", x.data(), n, 3)}), path);
  const Stored back = read_stored(path, "x");
  EXPECT_TRUE(same_bits(back.bytes.data(), x.data(), x.size() * sizeof(Real)));
  // The space reservation is trimmed: the file is no larger than HDF5 made it.
  EXPECT_LT(fs::file_size(path), x.size() * sizeof(Real) + std::size_t(n) * sizeof(Index) + 16 * 1024);
}

TEST(IoSnapshot, HdfWriteFailureDoesNotBreakLaterWritesOrExit) {
  // An HDF5 write that fails half-way (no reservation, file size limit): HDF5 1.10 would crash
  // at exit if the file were closed normally after that. The process must exit cleanly (ctest
  // reports a crash otherwise) and the same name must be writable again.
  TempDir tmp;
  const Index n = 100000;
  const auto x = random_reals(3 * std::size_t(n), 1);
  const fs::path partial = tmp.path() / "particles_000000.h5.partial";
  {
    FileSizeLimit limit(64 * 1024);
    h5::QuietErrors quiet;
    h5::WriteFile file(partial);
    EXPECT_THROW(h5::write_dataset(file, "x", h5::real_type(), hsize_t(n), 3, 3, x.data()), std::runtime_error);
  }  // abandoned here
  fs::remove(partial);
  SnapshotSeries series(tmp.path(), 3);
  const fs::path path = series.write(0.0, 0, {real_field("x", x.data(), n, 3)});
  const Stored back = read_stored(path, "x");
  EXPECT_TRUE(same_bits(back.bytes.data(), x.data(), x.size() * sizeof(Real)));
}

// ---- checkpoints ----------------------------------------------------------------------------------

TEST(IoCheckpoint, RoundTripIsBitExact) {
  TempDir tmp;
  const Index n = 1000;
  const auto x = random_reals(3 * n, 1), sigma = random_reals(9 * n, 2), rho = random_reals(n, 3),
             walls = random_reals(7 * 3, 4);
  const auto id = random_indices(n, 5), nb = random_indices(4 * n, 6);
  const std::vector<FieldRef> fields = {
      real_field("x", x.data(), n, 3),       real_field("sigma", sigma.data(), n, 9),
      real_field("rho", rho.data(), n),      index_field("id", id.data(), n),
      index_field("nb", nb.data(), n, 4),    real_field("walls", walls.data(), 7, 3),  // its own n
      real_field("empty", nullptr, 0, 3),
  };
  const std::map<std::string, std::string> meta = {
      {"config.hash", "3f2a"}, {"version", "0.1.0"}, {"empty", ""}, {"path/with/slashes", "ünïcode ✓"}};
  const fs::path path = tmp.path() / "sub" / "restart.h5";
  write_checkpoint(path, 0.1 + 0.2, 123456789012LL, 3, fields, meta);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial_path(path)));

  const Checkpoint c = read_checkpoint(path);
  EXPECT_EQ(c.time, 0.1 + 0.2);
  EXPECT_EQ(c.step, 123456789012LL);
  EXPECT_EQ(c.dimension, 3);
  EXPECT_EQ(c.metadata, meta);
  EXPECT_EQ(c.stored_real_bytes, int(sizeof(Real)));
  EXPECT_TRUE(c.conversion_note.empty());
  ASSERT_EQ(c.fields.size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const FieldRef& want = fields[i];
    const OwnedField& got = c.fields[i];  // same order as written
    SCOPED_TRACE(want.name);
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.type, want.type);
    EXPECT_EQ(got.components, want.components);
    EXPECT_EQ(got.n, want.n);
    const std::size_t count = std::size_t(want.n) * std::size_t(want.components);
    if (want.type == FieldRef::Type::real) {
      ASSERT_EQ(got.real.size(), count);
      EXPECT_TRUE(got.index.empty());
      EXPECT_TRUE(same_bits(got.real.data(), want.data, count * sizeof(Real)));
    } else {
      ASSERT_EQ(got.index.size(), count);
      EXPECT_TRUE(got.real.empty());
      EXPECT_TRUE(same_bits(got.index.data(), want.data, count * sizeof(Index)));
    }
  }
  EXPECT_EQ(&c.field("rho"), c.find("rho"));
  EXPECT_EQ(c.find("nope"), nullptr);
  EXPECT_THROW(c.field("nope"), std::out_of_range);

  // Writing the read-back fields again gives the same data: a restart can checkpoint again.
  std::vector<FieldRef> again;
  for (const auto& f : c.fields) again.push_back(f.ref());
  write_checkpoint(tmp.path() / "again.h5", c.time, c.step, c.dimension, again, c.metadata);
  const Checkpoint c2 = read_checkpoint(tmp.path() / "again.h5");
  ASSERT_EQ(c2.fields.size(), c.fields.size());
  for (std::size_t i = 0; i < c.fields.size(); ++i) {
    const auto& a = c.fields[i];
    const auto& b = c2.fields[i];
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.real.size(), b.real.size());
    ASSERT_EQ(a.index.size(), b.index.size());
    EXPECT_TRUE(same_bits(a.real.data(), b.real.data(), a.real.size() * sizeof(Real))) << a.name;
    EXPECT_TRUE(same_bits(a.index.data(), b.index.data(), a.index.size() * sizeof(Index))) << a.name;
  }
}

TEST(IoCheckpoint, OtherPrecisionIsConvertedWithANote) {
  // A checkpoint written by a build with the other Real, made by hand in the documented layout.
  TempDir tmp;
  using Other = std::conditional_t<sizeof(Real) == 8, float, double>;
  const hid_t other_type = sizeof(Other) == 8 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT;
  const std::vector<Other> values = {Other(1) / Other(3), Other(-2.5), Other(1e-3), Other(0)};
  const fs::path path = tmp.path() / "other.h5";
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    auto attr = [&](hid_t obj, const char* name, hid_t type, const void* v) {
      const hid_t a = H5Acreate2(obj, name, type, scalar, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, type, v);
      H5Aclose(a);
    };
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    const char* format = "geosph-checkpoint";
    const int version = 1, dim = 2, bytes = int(sizeof(Other));
    const double time = 4.0;
    const std::int64_t step = 9;
    attr(f, "format", str, &format);
    attr(f, "format_version", H5T_NATIVE_INT, &version);
    attr(f, "time", H5T_NATIVE_DOUBLE, &time);
    attr(f, "step", H5T_NATIVE_INT64, &step);
    attr(f, "dimension", H5T_NATIVE_INT, &dim);
    attr(f, "real_bytes", H5T_NATIVE_INT, &bytes);
    const hid_t g = H5Gcreate2(f, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[2] = {2, 2};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t d = H5Dcreate2(g, "v", other_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, other_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    const std::int64_t n = 2;
    const int comps = 2;
    attr(d, "n", H5T_NATIVE_INT64, &n);
    attr(d, "components", H5T_NATIVE_INT, &comps);
    H5Dclose(d);
    H5Sclose(space);
    H5Gclose(g);
    H5Gclose(H5Gcreate2(f, "metadata", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Tclose(str);
    H5Sclose(scalar);
    H5Fclose(f);
  }
  const Checkpoint c = read_checkpoint(path);
  EXPECT_EQ(c.stored_real_bytes, int(sizeof(Other)));
  EXPECT_FALSE(c.conversion_note.empty());
  EXPECT_TRUE(contains(c.conversion_note, path.string())) << c.conversion_note;
  const OwnedField& v = c.field("v");
  EXPECT_EQ(v.n, 2);
  EXPECT_EQ(v.components, 2);
  ASSERT_EQ(v.real.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(v.real[i], static_cast<Real>(values[i])) << i;
}

TEST(IoCheckpoint, DamagedOrForeignFilesAreErrorsNamingTheFile) {
  TempDir tmp;
  auto expect_error = [](const fs::path& p, const std::string& also) {
    try {
      read_checkpoint(p);
      ADD_FAILURE() << "expected std::runtime_error for " << p;
    } catch (const std::runtime_error& e) {
      EXPECT_TRUE(contains(e.what(), p.string())) << e.what();
      EXPECT_TRUE(contains(e.what(), also)) << e.what();
    }
  };
  expect_error(tmp.path() / "missing.h5", "no such file");

  const fs::path text = tmp.path() / "text.h5";
  std::ofstream(text) << "this is not HDF5\n";
  expect_error(text, "not a geosph checkpoint");

  const Index n = 5000;
  const auto v = random_reals(3 * n, 1);
  const fs::path good = tmp.path() / "good.h5";
  write_checkpoint(good, 1.0, 1, 3, {real_field("v", v.data(), n, 3)});

  // Cut in half, as a copy interrupted half-way would be.
  const fs::path cut = tmp.path() / "cut.h5";
  const std::string bytes = slurp(good);
  std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  expect_error(cut, "the file is damaged");

  // A dataset whose shape disagrees with its recorded size.
  const fs::path bad_n = tmp.path() / "bad_n.h5";
  fs::copy_file(good, bad_n);
  {
    const hid_t f = H5Fopen(bad_n.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "fields/v", H5P_DEFAULT);
    const hid_t a = H5Aopen(d, "n", H5P_DEFAULT);
    const std::int64_t wrong = n + 1;
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &wrong), 0);
    H5Aclose(a);
    H5Dclose(d);
    H5Fclose(f);
  }
  // The seal refuses it before HDF5 reads a byte.
  expect_error(bad_n, "the file is damaged");
  // Unsealed (as written before the seal): the reader's own shape check refuses it.
  const fs::path unsealed = tmp.path() / "unsealed_bad_n.h5";
  {
    const hid_t f = H5Fcreate(unsealed.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    auto attr = [&](hid_t obj, const char* name, hid_t type, const void* value) {
      const hid_t a = H5Acreate2(obj, name, type, scalar, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, type, value);
      H5Aclose(a);
    };
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    const char* format = "geosph-checkpoint";
    const int version = 1, dim = 3, bytes_real = int(sizeof(Real)), comps = 3;
    const double time = 1.0;
    const std::int64_t step = 1, wrong = n + 1;
    attr(f, "format", str, &format);
    attr(f, "format_version", H5T_NATIVE_INT, &version);
    attr(f, "time", H5T_NATIVE_DOUBLE, &time);
    attr(f, "step", H5T_NATIVE_INT64, &step);
    attr(f, "dimension", H5T_NATIVE_INT, &dim);
    attr(f, "real_bytes", H5T_NATIVE_INT, &bytes_real);
    const hid_t g = H5Gcreate2(f, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[2] = {hsize_t(n), 3};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t real = sizeof(Real) == 8 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT;
    const hid_t d = H5Dcreate2(g, "v", real, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, real, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    attr(d, "n", H5T_NATIVE_INT64, &wrong);
    attr(d, "components", H5T_NATIVE_INT, &comps);
    H5Dclose(d);
    H5Sclose(space);
    H5Gclose(g);
    H5Gclose(H5Gcreate2(f, "metadata", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Tclose(str);
    H5Sclose(scalar);
    H5Fclose(f);
  }
  expect_error(unsealed, "fields/v");

  // One flipped bit anywhere after the header: refused by the seal's checksum.
  const fs::path flipped = tmp.path() / "flipped.h5";
  std::string damaged = bytes;
  damaged[damaged.size() / 3] ^= 0x10;
  std::ofstream(flipped, std::ios::binary).write(damaged.data(), std::streamsize(damaged.size()));
  expect_error(flipped, "their checksum differs");
  // The seal itself damaged (its text).
  const fs::path header = tmp.path() / "header.h5";
  damaged = bytes;
  damaged[3] = 'X';
  std::ofstream(header, std::ios::binary).write(damaged.data(), std::streamsize(damaged.size()));
  expect_error(header, "its header is damaged");

  // Valid HDF5, but not a checkpoint.
  const fs::path foreign = tmp.path() / "foreign.h5";
  H5Fclose(H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  expect_error(foreign, "not a geosph checkpoint");
}

// The seal's hash (docs/output-format.md): a new checkpoint carries `xxh3_64`, the XXH3 of the
// bytes after the 512-byte header computed here independently (one-shot XXH3 over the whole tail
// against the writer's streamed one); a file sealed as before, with `fnv1a64` (the byte-wise
// FNV-1a, written out here), still reads, and a flipped bit in it is still found.
TEST(IoCheckpoint, SealIsXxh3AndTheEarlierFnvSealStillReads) {
  TempDir tmp;
  const Index n = 3000;
  const auto v = random_reals(3 * n, 7);
  const fs::path good = tmp.path() / "good.h5";
  write_checkpoint(good, 2.0, 3, 3, {real_field("v", v.data(), n, 3)});
  const std::string bytes = slurp(good);
  ASSERT_GT(bytes.size(), 512u);
  const std::string tail = bytes.substr(512);
  const std::string header = bytes.substr(0, 512);
  char expect[128];
  std::snprintf(expect, sizeof expect, "bytes %zu\nxxh3_64 %016llx\n", tail.size(),
                static_cast<unsigned long long>(XXH3_64bits(tail.data(), tail.size())));
  EXPECT_NE(header.find(expect), std::string::npos) << header.substr(0, 80);

  // The same file sealed the earlier way.
  std::uint64_t fnv = 1469598103934665603ull;
  for (unsigned char c : tail) {
    fnv ^= c;
    fnv *= 1099511628211ull;
  }
  std::string old_header(512, '\n');
  const int w = std::snprintf(old_header.data(), 512, "geosph-checkpoint-seal 1\nbytes %zu\nfnv1a64 %016llx\n", tail.size(),
                              static_cast<unsigned long long>(fnv));
  old_header[std::size_t(w)] = '\n';  // (snprintf's terminating zero)
  const fs::path old = tmp.path() / "old.h5";
  std::ofstream(old, std::ios::binary) << old_header << tail;
  const auto c = read_checkpoint(old);
  ASSERT_EQ(c.fields.size(), 1u);
  EXPECT_EQ(c.step, 3);
  ASSERT_EQ(c.fields[0].real.size(), v.size());  // (bit for bit: random_reals includes NaNs and infinities)
  EXPECT_EQ(std::memcmp(c.fields[0].real.data(), v.data(), v.size() * sizeof(Real)), 0);
  std::string damaged = old_header + tail;
  damaged[damaged.size() / 2] ^= 0x01;
  const fs::path old_flipped = tmp.path() / "old_flipped.h5";
  std::ofstream(old_flipped, std::ios::binary) << damaged;
  try {
    read_checkpoint(old_flipped);
    ADD_FAILURE() << "a flipped bit under an fnv1a64 seal was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("their checksum differs"), std::string::npos) << e.what();
  }
}

TEST(IoCheckpoint, RejectsBadArgumentsWithoutWritingAnything) {
  TempDir tmp;
  const auto v = random_reals(6, 1);
  const fs::path path = tmp.path() / "c.h5";
  EXPECT_THROW(write_checkpoint(path, 0, 0, 4, {real_field("v", v.data(), 2, 3)}), std::invalid_argument);
  EXPECT_THROW(write_checkpoint(path, 0, 0, 3, {real_field("v", v.data(), 2, 3), real_field("v", v.data(), 2, 3)}),
               std::invalid_argument);
  EXPECT_THROW(write_checkpoint(path, 0, 0, 3, {real_field("v", v.data(), 2, 0)}), std::invalid_argument);
  EXPECT_THROW(write_checkpoint(path, 0, 0, 3, {real_field("v", v.data(), 2, 3)}, {{"", "x"}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial_path(path)));
}

TEST(IoCheckpoint, DiskFullIsAnErrorAndLeavesNoFile) {
  TempDir tmp;
  const Index n = 50000;
  const auto v = random_reals(3 * std::size_t(n), 1);
  const fs::path path = tmp.path() / "restart.h5";
  {
    FileSizeLimit limit(64 * 1024);
    try {
      write_checkpoint(path, 1.0, 2, 3, {real_field("v", v.data(), n, 3)});
      FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
      EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial_path(path)));
  write_checkpoint(path, 1.0, 2, 3, {real_field("v", v.data(), n, 3)});
  EXPECT_EQ(read_checkpoint(path).field("v").real.size(), v.size());
}

TEST(IoCheckpoint, UnwritableLocationIsAnErrorNamingThePath) {
  TempDir tmp;
  const fs::path file = tmp.path() / "plain_file";
  std::ofstream(file) << "x";
  const fs::path path = file / "restart.h5";
  const auto v = random_reals(3, 1);
  try {
    write_checkpoint(path, 0, 0, 3, {real_field("v", v.data(), 1, 3)});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}
