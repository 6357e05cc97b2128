#pragma once
// Where the T pairs' reference weights come from (SolidParams::pair_weights; case key
// solid.pair_weights): kept per T-list entry or evaluated by each pass (tl/detail/passes.hpp
// pair_weights). A header of its own so that the case description names it without the solid.

namespace geosph::solid {

enum class PairWeightStorage { automatic, kept, evaluated };

/// automatic: kept on the host (the CPU step 1.2-1.3x faster), evaluated on the GPU, whose passes
/// are bound by what they read (kept, the 1e6 block's force pass took 1.84 ms against 1.15 ms
/// evaluated on an H100; docs/performance.md).
inline bool keeps_pair_weights(PairWeightStorage s, bool host) {
  return s == PairWeightStorage::kept || (s == PairWeightStorage::automatic && host);
}

}  // namespace geosph::solid
