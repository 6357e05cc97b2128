// Migration and ghosts (exchange.hpp): particles packed field by field into byte buffers, one per
// destination rank, swapped with Communicator::all_to_all, unpacked in source-rank order.
#include "geosph/parallel/exchange.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "geosph/core/particles/select.hpp"

namespace geosph::par {

namespace {

std::size_t element_bytes(const FieldInfo& f) {
  return std::size_t(f.components) * (f.type == FieldType::real ? sizeof(Real) : sizeof(Index));
}

template <int D>
char* field_bytes(ParticleSet<D>& ps, const FieldInfo& f) {
  auto& raw = ps.raw(f.name);
  return f.type == FieldType::real ? reinterpret_cast<char*>(raw.reals.data()) : reinterpret_cast<char*>(raw.indices.data());
}
template <int D>
const char* field_bytes(const ParticleSet<D>& ps, const FieldInfo& f) {
  return field_bytes(const_cast<ParticleSet<D>&>(ps), f);
}

template <int D>
void require_host(const ParticleSet<D>& ps, const char* what) {
  if (ps.space() != exec::MemorySpace::host)
    throw std::logic_error(std::string(what) + ": the particle set must be in host memory");
}

/// Every rank's set has the same fields (names, types, components, order): compared by a hash.
template <int D>
void require_same_fields(const Communicator& comm, const ParticleSet<D>& ps, const char* what) {
  std::string schema;
  for (const auto& f : ps.fields())
    schema += f.name + ":" + std::to_string(int(f.type)) + ":" + std::to_string(f.components) + ";";
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : schema) h = (h ^ c) * 1099511628211ull;
  const auto all = comm.all_gather(std::int64_t(h));
  for (std::size_t r = 0; r < all.size(); ++r)
    if (all[r] != all[0])
      throw std::logic_error(std::string(what) + ": rank " + std::to_string(r) + "'s particle fields differ from rank 0's (this rank " +
                             std::to_string(comm.rank()) + " has " + schema + ")");
}

template <int D>
void pack(std::vector<char>& buf, const ParticleSet<D>& ps, const std::vector<FieldInfo>& fields, Index i) {
  for (const auto& f : fields) {
    const std::size_t b = element_bytes(f);
    const char* src = field_bytes(ps, f) + std::size_t(i) * b;
    buf.insert(buf.end(), src, src + b);
  }
}

template <int D>
const char* unpack(const char* at, ParticleSet<D>& ps, const std::vector<FieldInfo>& fields, Index slot) {
  for (const auto& f : fields) {
    const std::size_t b = element_bytes(f);
    std::memcpy(field_bytes(ps, f) + std::size_t(slot) * b, at, b);
    at += b;
  }
  return at;
}

std::size_t bytes_per_particle(const std::vector<FieldInfo>& fields) {
  std::size_t b = 0;
  for (const auto& f : fields) b += element_bytes(f);
  return b;
}

template <int D>
ParticleSet<D> empty_like(const ParticleSet<D>& ps, Index n) {
  ParticleSet<D> out(exec::MemorySpace::host, n);
  for (const auto& f : ps.fields()) out.add_raw(f);
  return out;
}

/// Unpacks `recv` (by source rank) into out's slots from `first` on; returns the next slot.
/// Checks every buffer first (a whole number of particles, and what fits in `out`, or exactly
/// `expected[r]` particles from rank r when given), so nothing is written out of bounds.
template <int D>
Index unpack_all(const std::vector<std::vector<char>>& recv, ParticleSet<D>& out, const std::vector<FieldInfo>& fields, Index first,
                 const std::vector<Index>* expected = nullptr) {
  const std::size_t b = bytes_per_particle(fields);
  std::size_t total = 0;
  for (std::size_t r = 0; r < recv.size(); ++r) {
    const std::size_t bytes = recv[r].size();
    if ((b > 0 && bytes % b != 0) || (expected && bytes != std::size_t((*expected)[r]) * b))
      throw std::logic_error("parallel exchange: rank " + std::to_string(r) + " sent " + std::to_string(bytes) + " bytes, not " +
                             (expected ? std::to_string((*expected)[r]) + " particles" : std::string("whole particles")) + " of " +
                             std::to_string(b) + " bytes");
    total += b ? bytes / b : 0;
  }
  if (std::size_t(first) + total > std::size_t(out.size()))
    throw std::logic_error("parallel exchange: " + std::to_string(total) + " particles received for " +
                           std::to_string(out.size() - first) + " slots");
  Index slot = first;
  for (const auto& buf : recv) {
    const char* at = buf.data();
    for (std::size_t k = 0; b > 0 && k < buf.size() / b; ++k) at = unpack(at, out, fields, slot++);
  }
  return slot;
}

}  // namespace

template <int D>
ParticleSet<D> migrate(const Communicator& comm, const ParticleSet<D>& host, const std::vector<int>& destination) {
  require_host(host, "migrate");
  if (destination.size() != std::size_t(host.size()))
    throw std::invalid_argument("migrate: " + std::to_string(destination.size()) + " destinations for " + std::to_string(host.size()) +
                                " particles");
  require_same_fields(comm, host, "migrate");
  // Destinations checked on every rank and the verdict agreed, so that no rank waits in the
  // exchange while another has thrown.
  Index bad = -1;
  for (Index i = 0; i < host.size() && bad < 0; ++i)
    if (destination[std::size_t(i)] < 0 || destination[std::size_t(i)] >= comm.size()) bad = i;
  if (comm.max(bad >= 0 ? 1.0 : 0.0) > 0)
    throw std::invalid_argument(bad >= 0 ? "migrate: particle " + std::to_string(bad) + " sent to rank " +
                                               std::to_string(destination[std::size_t(bad)]) + " of " + std::to_string(comm.size())
                                         : std::string("migrate: another rank sent a particle to a rank that does not exist"));
  const auto fields = host.fields();
  std::vector<std::vector<char>> send(std::size_t(comm.size()));
  for (Index i = 0; i < host.size(); ++i) pack(send[std::size_t(destination[std::size_t(i)])], host, fields, i);
  const auto recv = comm.all_to_all(send);
  const std::size_t b = bytes_per_particle(fields);
  std::size_t n = 0;
  for (const auto& buf : recv) n += b ? buf.size() / b : 0;
  auto out = empty_like(host, Index(n));
  unpack_all(recv, out, fields, 0);
  return out;
}

template <int D>
ParticleSet<D> migrate_to_owners(const Communicator& comm, const ParticleSet<D>& host, const Decomposition<D>& dec) {
  if (dec.ranks() != comm.size())
    throw std::invalid_argument("migrate_to_owners: a decomposition into " + std::to_string(dec.ranks()) + " boxes for " +
                                std::to_string(comm.size()) + " ranks");
  const auto x = host.template get<Vec<D>>(geosph::field::position);
  std::vector<int> dest(std::size_t(host.size()));
  for (Index i = 0; i < host.size(); ++i) dest[std::size_t(i)] = dec.owner(x[i]);
  return migrate(comm, host, dest);
}

template <int D>
HaloPlan plan_halo(const Communicator& comm, const Decomposition<D>& dec, const ParticleSet<D>& owned, Real radius) {
  require_host(owned, "plan_halo");
  if (dec.ranks() != comm.size())
    throw std::invalid_argument("plan_halo: a decomposition into " + std::to_string(dec.ranks()) + " boxes for " +
                                std::to_string(comm.size()) + " ranks");
  HaloPlan plan;
  plan.send.resize(std::size_t(comm.size()));
  plan.owned = owned.size();
  plan.radius = radius;
  const auto x = owned.template get<Vec<D>>(geosph::field::position);
  for (Index i = 0; i < owned.size(); ++i)
    for (int r = 0; r < comm.size(); ++r)
      if (r != comm.rank() && dec.box(r).distance(x[i]) < radius) plan.send[std::size_t(r)].push_back(i);
  std::vector<std::vector<char>> counts(std::size_t(comm.size()));
  for (int r = 0; r < comm.size(); ++r) {
    const std::int64_t c = std::int64_t(plan.send[std::size_t(r)].size());
    counts[std::size_t(r)].resize(sizeof c);
    std::memcpy(counts[std::size_t(r)].data(), &c, sizeof c);
  }
  const auto got = comm.all_to_all(counts);
  plan.receive.resize(std::size_t(comm.size()));
  for (int r = 0; r < comm.size(); ++r) {
    std::int64_t c = 0;
    std::memcpy(&c, got[std::size_t(r)].data(), sizeof c);
    plan.receive[std::size_t(r)] = Index(c);
    plan.ghosts += Index(c);
  }
  return plan;
}

template <int D>
ParticleSet<D> with_ghosts(const Communicator& comm, const ParticleSet<D>& owned, const HaloPlan& plan) {
  require_host(owned, "with_ghosts");
  if (owned.size() != plan.owned)
    throw std::invalid_argument("with_ghosts: a plan for " + std::to_string(plan.owned) + " owned particles, the set has " +
                                std::to_string(owned.size()));
  require_same_fields(comm, owned, "with_ghosts");
  const auto fields = owned.fields();
  std::vector<std::vector<char>> send(std::size_t(comm.size()));
  for (int r = 0; r < comm.size(); ++r)
    for (Index i : plan.send[std::size_t(r)]) pack(send[std::size_t(r)], owned, fields, i);
  const auto recv = comm.all_to_all(send);
  auto out = empty_like(owned, plan.owned + plan.ghosts);
  for (const auto& f : fields)
    std::memcpy(field_bytes(out, f), field_bytes(owned, f), element_bytes(f) * std::size_t(owned.size()));
  const Index end = unpack_all(recv, out, fields, plan.owned, &plan.receive);
  if (end != plan.owned + plan.ghosts) throw std::logic_error("with_ghosts: received a number of ghosts other than planned");
  return out;
}

template <int D>
void refresh_ghosts(const Communicator& comm, ParticleSet<D>& local, const HaloPlan& plan, const std::vector<std::string>& names) {
  require_host(local, "refresh_ghosts");
  if (local.size() != plan.owned + plan.ghosts)
    throw std::invalid_argument("refresh_ghosts: the set has " + std::to_string(local.size()) + " particles, the plan " +
                                std::to_string(plan.owned) + " owned + " + std::to_string(plan.ghosts) + " ghosts");
  std::vector<FieldInfo> fields;
  for (const auto& n : names) fields.push_back(local.raw(n).info);
  std::vector<std::vector<char>> send(std::size_t(comm.size()));
  for (int r = 0; r < comm.size(); ++r)
    for (Index i : plan.send[std::size_t(r)]) pack(send[std::size_t(r)], local, fields, i);
  const auto recv = comm.all_to_all(send);
  const Index end = unpack_all(recv, local, fields, plan.owned, &plan.receive);
  if (end != plan.owned + plan.ghosts) throw std::logic_error("refresh_ghosts: received a number of ghosts other than planned");
}

std::vector<std::vector<char>> GhostLayer::exchange(const std::vector<std::vector<char>>& send, std::size_t element_bytes) {
  auto recv = comm_.all_to_all(send);
  for (int r = 0; r < comm_.size(); ++r)
    if (recv[std::size_t(r)].size() != std::size_t(plan_.receive[std::size_t(r)]) * element_bytes)
      throw std::logic_error("GhostLayer::refresh: rank " + std::to_string(r) + " sent " + std::to_string(recv[std::size_t(r)].size()) +
                             " bytes, " + std::to_string(plan_.receive[std::size_t(r)]) + " ghosts of " + std::to_string(element_bytes) +
                             " planned");
  return recv;
}

GhostLayer::GhostLayer(const Communicator& comm, HaloPlan plan) : comm_(comm), plan_(std::move(plan)) {
  const std::size_t ranks = plan_.send.size();
  first_send_.assign(ranks + 1, 0);
  first_ghost_.assign(ranks + 1, 0);
  for (std::size_t r = 0; r < ranks; ++r) {
    first_send_[r + 1] = first_send_[r] + plan_.send[r].size();
    first_ghost_[r + 1] = first_ghost_[r] + std::size_t(plan_.receive[r]);
  }
}

void GhostLayer::refresh(void* data, std::size_t element_bytes, exec::MemorySpace space) {
  refresh_many({{data, element_bytes}}, space);
}

void GhostLayer::refresh_many(const std::vector<Field>& fields, exec::MemorySpace space) {
  if (fields.empty()) return;
  const std::size_t ranks = std::size_t(comm_.size());
  // A particle's record in the messages: its element of each array in turn.
  std::size_t record = 0;
  for (const auto& f : fields) record += f.element_bytes;
  const std::size_t sent = first_send_[ranks], ghosts = first_ghost_[ranks];
  // (the layer's own buffers, kept from refresh to refresh: no allocation a pass once they grew)
  auto& send = send_;
  send.resize(ranks);
  for (std::size_t r = 0; r < ranks; ++r) {
    send[r].clear();
    send[r].reserve(plan_.send[r].size() * record);
  }
  const bool host = space == exec::MemorySpace::host;
  if (!host) {
    // Each array's send entries packed on the device one after the other (array by array, all
    // ranks' entries in rank order), copied down as one buffer and cut into the ranks' messages.
    if (send_device_.size() != Index(sent)) {
      std::vector<Index> all;
      all.reserve(sent);
      for (const auto& s : plan_.send) all.insert(all.end(), s.begin(), s.end());
      send_device_ = exec::Array<Index>(space, Index(sent), "halo send entries");
      exec::copy_bytes(space, send_device_.data(), exec::MemorySpace::host, all.data(), sizeof(Index) * sent);
    }
    const std::size_t stage = std::max(sent, ghosts) * record;
    if (std::size_t(stage_device_.size()) < stage) stage_device_ = exec::Array<char>(space, Index(stage), "halo buffer");
    std::size_t at = 0;
    for (const auto& f : fields) {
      exec::gather_bytes(space, stage_device_.data() + at, f.data, send_device_.data(), Index(sent), f.element_bytes);
      at += sent * f.element_bytes;
    }
    packed_.resize(sent * record);
    exec::copy_bytes(exec::MemorySpace::host, packed_.data(), space, stage_device_.data(), packed_.size());
    for (std::size_t r = 0; r < ranks; ++r) {
      std::size_t array_at = 0;
      for (const auto& f : fields) {
        const char* from = packed_.data() + array_at + first_send_[r] * f.element_bytes;
        send[r].insert(send[r].end(), from, from + plan_.send[r].size() * f.element_bytes);
        array_at += sent * f.element_bytes;
      }
    }
  } else {
    for (std::size_t r = 0; r < ranks; ++r)
      for (const auto& f : fields) {
        const char* src = static_cast<const char*>(f.data);
        for (Index i : plan_.send[r]) send[r].insert(send[r].end(), src + std::size_t(i) * f.element_bytes, src + std::size_t(i + 1) * f.element_bytes);
      }
  }
  const auto recv = exchange(send, record);
  // Rank r's message: its ghosts' elements of each array in turn; the ghosts follow the owned
  // particles, by source rank.
  if (host) {
    for (std::size_t r = 0; r < ranks; ++r) {
      std::size_t at = 0;
      for (const auto& f : fields) {
        const std::size_t bytes = std::size_t(plan_.receive[r]) * f.element_bytes;
        char* dst = static_cast<char*>(f.data) + (std::size_t(plan_.owned) + first_ghost_[r]) * f.element_bytes;
        if (bytes > 0) std::memcpy(dst, recv[r].data() + at, bytes);
        at += bytes;
      }
    }
  } else {
    // Rearranged array by array (each array's ghosts in rank order), copied up as one buffer and
    // from there into each array's ghost block on the device.
    auto& ghost_bytes = packed_;  // (the packed sends are out)
    ghost_bytes.clear();
    std::size_t array_at = 0;  // where the array's block starts in each rank's message, per ghost
    for (const auto& f : fields) {
      for (std::size_t r = 0; r < ranks; ++r) {
        const char* from = recv[r].data() + std::size_t(plan_.receive[r]) * array_at;
        ghost_bytes.insert(ghost_bytes.end(), from, from + std::size_t(plan_.receive[r]) * f.element_bytes);
      }
      array_at += f.element_bytes;
    }
    exec::copy_bytes(space, stage_device_.data(), exec::MemorySpace::host, ghost_bytes.data(), ghost_bytes.size());
    std::size_t at = 0;
    for (const auto& f : fields) {
      char* dst = static_cast<char*>(f.data) + std::size_t(plan_.owned) * f.element_bytes;
      exec::copy_bytes(space, dst, space, stage_device_.data() + at, ghosts * f.element_bytes);
      at += ghosts * f.element_bytes;
    }
  }
}

std::int64_t GhostLayer::sum_before(std::int64_t v) {
  const auto all = comm_.all_gather(v);
  std::int64_t s = 0;
  for (int r = 0; r < comm_.rank(); ++r) s += all[std::size_t(r)];
  return s;
}

GlobalNumbering number_globally(const Communicator& comm, GhostLayer& layer) {
  const auto counts = comm.all_gather(std::int64_t(layer.owned()));
  GlobalNumbering g;
  for (int r = 0; r < comm.size(); ++r) {
    if (r < comm.rank()) g.first += counts[std::size_t(r)];
    g.total += counts[std::size_t(r)];
  }
  g.of_local.assign(std::size_t(layer.local()), -1);
  for (Index i = 0; i < layer.owned(); ++i) g.of_local[std::size_t(i)] = g.first + i;
  layer.refresh(g.of_local.data(), sizeof(std::int64_t));
  return g;
}

template <int D>
RankPart<D> split_over_ranks(const Communicator& comm, const ParticleSet<D>& share, Real reach) {
  require_host(share, "split_over_ranks");
  RankPart<D> part;
  const auto x = share.template get<Vec<D>>(geosph::field::position);
  part.decomposition = Decomposition<D>::bisect(comm, std::vector<Vec<D>>(x.data(), x.data() + x.size()));
  const ParticleSet<D> owned = migrate_to_owners(comm, share, part.decomposition);
  part.halo = std::make_unique<GhostLayer>(comm, plan_halo(comm, part.decomposition, owned, reach));
  part.local = with_ghosts(comm, owned, part.halo->plan());
  return part;
}

template <int D>
ParticleSet<D> strided_share(const Communicator& comm, const ParticleSet<D>& all) {
  std::vector<Index> mine;
  for (Index i = comm.rank(); i < all.size(); i += comm.size()) mine.push_back(i);
  return select_particles(all, mine);
}

#define GEOSPH_PAR_INSTANTIATE(D)                                                                                         \
  template ParticleSet<D> migrate<D>(const Communicator&, const ParticleSet<D>&, const std::vector<int>&);               \
  template ParticleSet<D> migrate_to_owners<D>(const Communicator&, const ParticleSet<D>&, const Decomposition<D>&);     \
  template HaloPlan plan_halo<D>(const Communicator&, const Decomposition<D>&, const ParticleSet<D>&, Real);             \
  template ParticleSet<D> with_ghosts<D>(const Communicator&, const ParticleSet<D>&, const HaloPlan&);                   \
  template void refresh_ghosts<D>(const Communicator&, ParticleSet<D>&, const HaloPlan&, const std::vector<std::string>&); \
  template RankPart<D> split_over_ranks<D>(const Communicator&, const ParticleSet<D>&, Real);                            \
  template ParticleSet<D> strided_share<D>(const Communicator&, const ParticleSet<D>&);
GEOSPH_PAR_INSTANTIATE(2)
GEOSPH_PAR_INSTANTIATE(3)
#undef GEOSPH_PAR_INSTANTIATE

}  // namespace geosph::par
