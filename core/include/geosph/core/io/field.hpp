#pragma once
// Named host arrays handed to the writers (snapshots, checkpoints) without copying.
//
// A FieldRef is a non-owning view: n items of `components` contiguous values each, either Real or
// Index. Vectors (Vec<D>) and tensors (Mat<D>, column-major as Eigen stores them) are simply
// fields with D or D*D components, so an std::vector<Vec3> or a host exec::Array<Mat2> can be
// passed as it is. Device data must be mirrored to the host first (exec::to_host).
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/types.hpp"

namespace geosph::io {

struct FieldRef {
  enum class Type { real, index };

  std::string name;
  Type type = Type::real;
  int components = 1;
  Index n = 0;
  const void* data = nullptr;  // n * components values of Real or Index
};

/// Field made of Real values (a scalar field for components == 1).
inline FieldRef real_field(std::string name, const Real* data, Index n, int components = 1) {
  return {std::move(name), FieldRef::Type::real, components, n, data};
}

/// Field made of Index values (ids, flags, counts).
inline FieldRef index_field(std::string name, const Index* data, Index n, int components = 1) {
  return {std::move(name), FieldRef::Type::index, components, n, data};
}

/// Field of fixed-size vectors or matrices: Vec<D> gives D components, Mat<D> gives D*D
/// (column-major). Works for Real, Index and the small Eigen types of types.hpp.
template <class T>
FieldRef make_field(std::string name, const T* data, Index n) {
  if constexpr (std::is_same_v<T, Real>) {
    return real_field(std::move(name), data, n, 1);
  } else if constexpr (std::is_same_v<T, Index>) {
    return index_field(std::move(name), data, n, 1);
  } else {
    using Scalar = typename T::Scalar;
    static_assert(std::is_same_v<Scalar, Real>, "vector/tensor fields must hold Real values");
    static_assert(T::SizeAtCompileTime > 0, "only fixed-size Eigen types are fields");
    // Contiguity is what the writers rely on: an array of T is an array of Reals.
    static_assert(sizeof(T) == sizeof(Real) * T::SizeAtCompileTime, "padded Eigen type");
    return real_field(std::move(name), reinterpret_cast<const Real*>(data), n,
                      int(T::SizeAtCompileTime));
  }
}

/// Field view of a host exec::Array (throws std::invalid_argument for device memory: the
/// writers read the pointer on the host).
template <class T>
FieldRef make_field(std::string name, const exec::Array<T>& a) {
  if (a.space() != exec::MemorySpace::host)
    throw std::invalid_argument("field '" + name + "' (array '" + a.label() +
                                "') lives in device memory: write a host mirror");
  return make_field(std::move(name), a.data(), a.size());
}

}  // namespace geosph::io
