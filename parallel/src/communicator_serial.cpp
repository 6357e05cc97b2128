// Communicator without MPI (built when CMake found no MPI): one rank, collectives are identities.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "geosph/parallel/communicator.hpp"

namespace geosph::par {

bool built_with_mpi() { return false; }

Communicator Communicator::world() { return Communicator(); }
double Communicator::sum(double v) const { return v; }
std::int64_t Communicator::sum(std::int64_t v) const { return v; }
double Communicator::min(double v) const { return v; }
double Communicator::max(double v) const { return v; }
std::vector<double> Communicator::sum(const std::vector<double>& v) const { return v; }
std::vector<double> Communicator::min(const std::vector<double>& v) const { return v; }
std::vector<double> Communicator::max(const std::vector<double>& v) const { return v; }
std::vector<std::int64_t> Communicator::all_gather(std::int64_t v) const { return {v}; }
std::vector<std::vector<char>> Communicator::all_to_all(const std::vector<std::vector<char>>& send) const {
  if (send.size() != 1) throw std::invalid_argument("Communicator::all_to_all: " + std::to_string(send.size()) + " buffers for 1 rank");
  return send;
}
void Communicator::barrier() const {}
int Communicator::node_rank() const { return 0; }
void Communicator::abort(int code) const { std::exit(code); }

MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;

}  // namespace geosph::par
