#pragma once
// SoA particle set with named fields. A field is one contiguous array of a single type
// (Real, Index, Vec<D> or Mat<D>), allocated only when a scene asks for it, in the memory space
// where the run executes. Kernels get typed views; output and checkpoints see the same fields
// through their names.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/types.hpp"

namespace geosph {

enum class FieldType { real, index };

/// A field accessed that the set lacks, or with another type or number of components than it
/// has. In the program's own code a bug; on --resume, a checkpoint whose fields do not fit the
/// case (the driver reports that as bad input, naming the field).
struct FieldLayoutError : std::logic_error {
  using std::logic_error::logic_error;
};

struct FieldInfo {
  std::string name;
  FieldType type;
  int components;  // 1, D or D*D
};

/// How a C++ element type maps onto a field: scalar type and number of components.
template <class T, int D>
struct FieldTraits;
template <int D>
struct FieldTraits<Real, D> {
  static constexpr FieldType type = FieldType::real;
  static constexpr int components = 1;
};
template <int D>
struct FieldTraits<Index, D> {
  static constexpr FieldType type = FieldType::index;
  static constexpr int components = 1;
};
template <int D>
struct FieldTraits<Vec<D>, D> {
  static constexpr FieldType type = FieldType::real;
  static constexpr int components = D;
};
template <int D>
struct FieldTraits<Mat<D>, D> {
  static constexpr FieldType type = FieldType::real;
  static constexpr int components = D * D;
};

/// Names of the fields every solid scene has (method.md §1).
namespace field {
inline constexpr const char* position = "x";
inline constexpr const char* ref_position = "X";
inline constexpr const char* velocity = "v";
inline constexpr const char* mass = "m";
inline constexpr const char* ref_volume = "V0";
inline constexpr const char* body = "body";
}  // namespace field

template <int D>
class ParticleSet {
 public:
  struct Field {
    FieldInfo info;
    exec::Array<Real> reals;    // used when info.type == real: n * components values
    exec::Array<Index> indices; // used when info.type == index
  };

  ParticleSet() = default;
  ParticleSet(exec::MemorySpace space, Index n) : space_(space), n_(n) {}

  Index size() const { return n_; }
  exec::MemorySpace space() const { return space_; }
  static constexpr int dimension = D;

  /// Allocate a zero-filled field. Adding a field twice is a logic error.
  template <class T>
  exec::View<T> add(const std::string& name) {
    using Tr = FieldTraits<T, D>;
    if (has(name)) throw std::logic_error("particle field '" + name + "' exists already");
    add_raw({name, Tr::type, Tr::components});
    return get<T>(name);
  }

  void add_raw(const FieldInfo& info);

  /// Typed view of an existing field; wrong name or type is a logic error naming both.
  template <class T>
  exec::View<T> get(const std::string& name) {
    using Tr = FieldTraits<T, D>;
    Field& f = checked(name, Tr::type, Tr::components);
    void* p = Tr::type == FieldType::real ? static_cast<void*>(f.reals.data())
                                          : static_cast<void*>(f.indices.data());
    return {static_cast<T*>(p), n_};
  }
  template <class T>
  exec::View<const T> get(const std::string& name) const {
    return const_cast<ParticleSet*>(this)->get<T>(name);
  }

  bool has(const std::string& name) const { return fields_.count(name) > 0; }
  std::vector<FieldInfo> fields() const;
  Field& raw(const std::string& name);
  const Field& raw(const std::string& name) const;

  /// A copy of every field in host memory (for output, checkpoints, tests).
  ParticleSet to_host() const;
  /// A copy of every field in `space` (upload of a generated host set).
  ParticleSet copy_to(exec::MemorySpace space) const;

  /// Bytes held by all fields.
  std::size_t bytes() const;

 private:
  Field& checked(const std::string& name, FieldType type, int components);

  exec::MemorySpace space_ = exec::MemorySpace::host;
  Index n_ = 0;
  std::map<std::string, Field> fields_;
  std::vector<std::string> order_;  // insertion order, for output
};

extern template class ParticleSet<2>;
extern template class ParticleSet<3>;

}  // namespace geosph
