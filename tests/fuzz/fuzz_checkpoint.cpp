// Fuzz harness for the checkpoint reader and --resume (issue 26). A small solid case (a
// Mohr-Coulomb block, a moving plate, a supported base, a surface load) writes a checkpoint;
// each input then damages it, one of two ways:
//  - bytes: bits flipped, spans cut, repeated or overwritten in the HDF5 file itself;
//  - structure: a field dropped, renamed, resized, retyped, given NaN, huge or out-of-range
//    values (body ids, kinds, support bits), the dimension, step or time changed, metadata
//    (the case's record, the field list, the hash) cut or mutated as text.
// Every input goes through read_checkpoint and particles_from_checkpoint; every `--resume-every`
// -th one through the whole `geosph run --resume` path (run_case: the record, the case and the
// fit checks, the case's set-up, zero steps, the outputs). A clean outcome is a refusal
// (std::invalid_argument or std::runtime_error naming the file, or an exit code 2/3 from
// run_case) or a run that starts; a finding is a std::logic_error, an exit code 5 (internal), an
// unexpected exception type, a crash, a sanitizer report or a hang. Findings are kept as
// fuzz-checkpoint-<input>.h5 in --findings.
//
//   geosph_fuzz_checkpoint --inputs N [--seed S] [--resume-every K] [--work DIR] [--findings DIR] [--only I]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "geosph/scene/case_spec.hpp"
#include "exit_codes.hpp"
#include "geosph/core/config/document.hpp"
#include "geosph/core/io/checkpoint.hpp"
#include "geosph/core/particles/particle_io.hpp"
#include "mutator.hpp"
#include "runner.hpp"

namespace fs = std::filesystem;
using namespace geosph;

namespace {

const char* case_text = R"([case]
name = "fuzz-resume"
dimension = 2
[particles]
spacing = 0.01
[material]
model = "mohr_coulomb"
E = 1e7
nu = 0.3
cohesion = 2e4
friction_angle = 30.0
eps_limit = 0.05
[[bodies]]
name = "sample"
density = 2000.0
shape = { type = "box", min = [0.0, 0.0], max = [0.08, 0.08] }
[[bodies]]
name = "plate"
density = 2000.0
kind = "tool"
velocity = [0.0, -0.1]
shape = { type = "box", min = [0.0, 0.095], max = [0.08, 0.11] }
[[constraints]]
body = "sample"
region = { type = "box", min = [0.0, 0.0], max = [0.08, 0.012] }
fix = ["x", "y"]
[[loads]]
name = "side"
body = "sample"
region = { type = "box", min = [0.07, 0.02], max = [0.09, 0.06] }
pressure = 1e3
[time]
dt = 1e-5
steps = STEPS
[output]
checkpoint_every = 0
fields = ["v", "body"]
)";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Case {
  scene::CaseSpec spec;
  app::RunOptions opt;
};

Case make_case(int steps, const fs::path& case_file, const fs::path& out) {
  std::string text = case_text;
  text.replace(text.find("STEPS"), 5, std::to_string(steps));
  std::ofstream(case_file) << text;
  const auto doc = config::Document::parse(text, case_file.string());
  Case c{scene::read_case(doc), {}};
  c.opt.case_file = case_file;
  c.opt.out_dir = out;
  c.opt.backend = exec::Backend::serial;
  c.opt.quiet = true;
  c.opt.overwrite = true;
  c.opt.effective_config = doc.dump_toml();
  return c;
}

// One structural damage to a checkpoint (in place).
void damage(io::Checkpoint& c, fuzz::Rng& rng, const std::vector<std::string>& dict) {
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), 1e308, -1e308, 0.0, -1.0, 1e-320};
  const std::int32_t ispecials[] = {-1, 2, 3, 4, 7, 99, 1 << 30, std::numeric_limits<std::int32_t>::min()};
  if (c.fields.empty()) return;
  io::OwnedField& f = c.fields[rng.below(c.fields.size())];
  switch (rng.below(11)) {
    case 0: c.fields.erase(c.fields.begin() + std::ptrdiff_t(rng.below(c.fields.size()))); break;
    case 1: f.name = dict[rng.below(dict.size())]; break;
    case 2: {  // fewer or more particles in one field
      const Index n = rng.chance(50) ? Index(rng.below(std::size_t(f.n) + 1)) : f.n + 1 + Index(rng.below(8));
      f.real.resize(f.type == io::FieldRef::Type::real ? std::size_t(n) * std::size_t(f.components) : 0);
      f.index.resize(f.type == io::FieldRef::Type::index ? std::size_t(n) * std::size_t(f.components) : 0);
      f.n = n;
      break;
    }
    case 3: {  // other components, the values regrouped
      const int k = 1 + int(rng.below(9));
      const std::size_t total = f.type == io::FieldRef::Type::real ? f.real.size() : f.index.size();
      f.components = k;
      f.n = Index(total / std::size_t(k));
      f.real.resize(f.type == io::FieldRef::Type::real ? std::size_t(f.n) * std::size_t(k) : 0);
      f.index.resize(f.type == io::FieldRef::Type::index ? std::size_t(f.n) * std::size_t(k) : 0);
      break;
    }
    case 4: {  // the other type
      if (f.type == io::FieldRef::Type::real) {
        f.index.assign(f.real.size(), 0);
        for (std::size_t j = 0; j < f.real.size(); ++j)
          f.index[j] = std::isfinite(f.real[j]) && std::abs(f.real[j]) < 1e9 ? std::int32_t(f.real[j]) : -1;
        f.real.clear();
        f.type = io::FieldRef::Type::index;
      } else {
        f.real.assign(f.index.begin(), f.index.end());
        f.index.clear();
        f.type = io::FieldRef::Type::real;
      }
      break;
    }
    case 5:
    case 6: {  // special values at a few entries
      for (int r = 0; r < 1 + int(rng.below(4)); ++r) {
        if (f.type == io::FieldRef::Type::real && !f.real.empty())
          f.real[rng.below(f.real.size())] = Real(specials[rng.below(std::size(specials))]);
        else if (!f.index.empty())
          f.index[rng.below(f.index.size())] = ispecials[rng.below(std::size(ispecials))];
      }
      break;
    }
    case 7: c.dimension = int(rng.below(5)); break;
    case 8: c.step = rng.chance(50) ? -1 - std::int64_t(rng.below(100)) : std::int64_t(rng.next() >> 1); break;
    case 9: c.time = specials[rng.below(std::size(specials))]; break;
    default: {  // the metadata: a key removed, or its text mutated
      if (c.metadata.empty()) break;
      auto it = c.metadata.begin();
      std::advance(it, std::ptrdiff_t(rng.below(c.metadata.size())));
      if (rng.chance(30)) c.metadata.erase(it);
      else fuzz::mutate(it->second, rng, dict, {});
    }
  }
}

bool write(const fs::path& p, const io::Checkpoint& c) {
  std::vector<io::FieldRef> refs;
  for (const auto& f : c.fields) refs.push_back(f.ref());
  try {
    io::write_checkpoint(p, c.time, c.step, c.dimension, refs, c.metadata);
    return true;
  } catch (const std::invalid_argument&) {
    return false;  // the writer refuses it (inconsistent sizes, bad dimension): not an input
  }
}

}  // namespace

int main(int argc, char** argv) {
  long long inputs = 1000, only = -1, resume_every = 20, first = 0;
  std::uint64_t seed = 1;
  fs::path work = fs::temp_directory_path() / ("geosph_fuzz_ck_" + std::to_string(::getpid()));
  fs::path findings = ".";
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (a + 1 >= argc) {
      std::fprintf(stderr, "geosph_fuzz_checkpoint: %s needs a value\n", s.c_str());
      return 2;
    }
    const std::string v = argv[++a];
    if (s == "--inputs") inputs = std::atoll(v.c_str());
    else if (s == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (s == "--resume-every") resume_every = std::max(1LL, std::atoll(v.c_str()));
    else if (s == "--work") work = v;
    else if (s == "--findings") findings = v;
    else if (s == "--only") only = std::atoll(v.c_str());
    else if (s == "--first") first = std::max(0LL, std::atoll(v.c_str()));  // a shard: inputs first ... first + inputs - 1
    else {
      std::fprintf(stderr, "geosph_fuzz_checkpoint: unknown argument %s\n", s.c_str());
      return 2;
    }
  }
  fs::create_directories(work);
  // The base checkpoint: the case run for 3 steps.
  const Case base = make_case(3, work / "case.toml", work / "base");
  if (app::run_case(base.spec, base.opt) != 0) {
    std::fprintf(stderr, "geosph_fuzz_checkpoint: the base case did not run\n");
    return 2;
  }
  const fs::path base_file = work / "base" / "checkpoint.h5";
  const std::string base_bytes = slurp(base_file);
  const io::Checkpoint base_ck = io::read_checkpoint(base_file);
  std::vector<std::string> dict = {"x", "X", "v", "F", "body", "kind", "fixed", "tau", "eps_p", "damage", "m", "V0",
                                   "", "case", "config", "fields", "particles", "config_hash", "nan", "1e308", "-1"};
  for (const auto& f : base_ck.fields) dict.push_back(f.name);
  Case resumed = make_case(3, work / "case.toml", work / "resumed");

  long long clean = 0, started = 0, refused_by_writer = 0, found = 0, resumes = 0;
  const fs::path input = work / "input.h5";
  // Input i depends on (seed, i) alone, so shards [first, first + inputs) of one seed together
  // are exactly the inputs of one longer run.
  for (long long i = only >= 0 ? only : first; i < (only >= 0 ? only + 1 : first + inputs); ++i) {
    fuzz::Rng rng(seed * 0x100000001b3ull + std::uint64_t(i) * 0x9e3779b97f4a7c15ull + 7);
    if (rng.chance(50)) {
      std::string bytes = base_bytes;
      const int edits = 1 + int(rng.below(8));
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = rng.below(bytes.size());
        switch (rng.below(4)) {
          case 0: bytes[at] ^= char(1u << rng.below(8)); break;
          case 1: bytes[at] = char(rng.below(256)); break;
          case 2: bytes.resize(std::max<std::size_t>(1, at)); break;  // cut
          default: bytes.insert(at, bytes.substr(rng.below(bytes.size()), 1 + rng.below(64)));
        }
        if (bytes.empty()) bytes = "x";
      }
      std::ofstream(input, std::ios::binary | std::ios::trunc) << bytes;
    } else {
      io::Checkpoint c = base_ck;
      const int edits = 1 + int(rng.below(3));
      for (int e = 0; e < edits; ++e) damage(c, rng, dict);
      if (!write(input, c)) {
        ++refused_by_writer;
        continue;
      }
    }
    std::string problem;
    try {
      const io::Checkpoint c = io::read_checkpoint(input);
      if (c.dimension == 2) (void)particles_from_checkpoint<2>(c, input.string());
      else if (c.dimension == 3) (void)particles_from_checkpoint<3>(c, input.string());
      ++clean;
    } catch (const std::invalid_argument&) {
      ++clean;
    } catch (const std::logic_error& e) {
      problem = std::string("reader: internal error (std::logic_error): ") + e.what();
    } catch (const std::runtime_error&) {
      ++clean;  // read_checkpoint's refusal of a damaged file, naming it
    } catch (const std::exception& e) {
      problem = std::string("reader: unexpected exception: ") + e.what();
    }
    if (problem.empty() && (i % resume_every == 0 || only >= 0)) {
      ++resumes;
      resumed.opt.resume = input;
      try {
        const int code = app::run_case(resumed.spec, resumed.opt);
        if (code == 0) ++started;
        else if (code == app::exit_internal) problem = "resume: exit code " + std::to_string(code) + " (internal error)";
      } catch (const std::invalid_argument&) {
        // main() reports it as bad input (exit 2): clean
      } catch (const std::logic_error& e) {
        problem = std::string("resume: internal error (std::logic_error): ") + e.what();
      } catch (const std::runtime_error&) {
        // main() prints it and exits 1 (the run failed, with its message): clean
      } catch (const std::exception& e) {
        problem = std::string("resume: exception escaped run_case: ") + e.what();
      }
    }
    if (!problem.empty()) {
      ++found;
      const fs::path out = findings / ("fuzz-checkpoint-" + std::to_string(i) + ".h5");
      std::error_code ec;
      fs::copy_file(input, out, fs::copy_options::overwrite_existing, ec);
      std::fprintf(stderr, "finding: input %lld (%s): %s\n", i, out.string().c_str(), problem.c_str());
    }
  }
  std::error_code ec;
  fs::remove_all(work, ec);
  std::printf("geosph_fuzz_checkpoint: %lld inputs (seed %llu, inputs %lld to %lld): %lld read or refused cleanly, %lld not "
              "writable (skipped), %lld through --resume (%lld started), %lld findings\n", only >= 0 ? 1 : inputs,
              (unsigned long long)seed, only >= 0 ? only : first, only >= 0 ? only : first + inputs - 1, clean,
              refused_by_writer, resumes, started, found);
  return found ? 1 : 0;
}
