#pragma once
// Small-tensor math (host and device): tensor helpers, symmetric eigen-decomposition, functions
// of symmetric matrices, polar decomposition. See docs/math.md.
#include "geosph/core/math/polar.hpp"
#include "geosph/core/math/scalar.hpp"
#include "geosph/core/math/sym_eig.hpp"
#include "geosph/core/math/sym_func.hpp"
#include "geosph/core/math/tensor.hpp"
