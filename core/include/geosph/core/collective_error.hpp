#pragma once
// Errors that every MPI rank meets alike (docs/parallel.md "The program on ranks"): a driver on
// ranks can still take a collective step after catching one (agree, write the stopped state, say
// it once), which it cannot after an error met on one rank alone (the others wait in an exchange).
#include <stdexcept>

namespace geosph {

/// A stop decided over the ranks (from a reduction every rank takes part in, or a distributed
/// solver's global verdict), so thrown on every rank at the same point.
struct CollectiveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A refusal of the input decided over the ranks (what a set-up cannot do on ranks, a halo too
/// narrow for the case), so thrown on every rank at the same point.
struct CollectiveRefusal : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

}  // namespace geosph
