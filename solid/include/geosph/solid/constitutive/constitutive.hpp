#pragma once
// Pointwise constitutive updates of the Hencky finite-strain elastoplastic solid
// (docs/constitutive.md): elasticity, the return mappings and the tensor-level stress update.
#include "geosph/solid/constitutive/common.hpp"
#include "geosph/solid/constitutive/drucker_prager.hpp"
#include "geosph/solid/constitutive/elastic.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/constitutive/mohr_coulomb.hpp"
#include "geosph/solid/constitutive/rankine.hpp"
#include "geosph/solid/constitutive/stress_update.hpp"
