// Fuzz harness for the case reader (issue 26): mutated case files through what `geosph run`
// does before it builds anything (config::Document::parse with overrides, read_case, the
// effective configuration). A clean rejection is a ConfigError or std::invalid_argument (exit 2
// with a located message); anything else is a finding: a std::logic_error (the program's
// "internal error"), another exception type, and of course a crash, a sanitizer report or a hang
// (the script's timeout). Findings are written to FINDINGS_DIR as fuzz-case-<input>.toml.
//
//   geosph_fuzz_case --inputs N [--seed S] [--findings DIR] [--only I] CORPUS...
// CORPUS: case files or directories searched for *.toml. Input i is base file i mod count,
// mutated by an Rng seeded with (seed, i): `--only i` reproduces it (and prints it).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "geosph/scene/case_spec.hpp"
#include "geosph/core/config/document.hpp"
#include "mutator.hpp"

namespace fs = std::filesystem;
using namespace geosph;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// TOML syntax, extreme and malformed values, and the words of the corpus (keys, table names,
// model and shape names): what a mutation can put where a value or a key was.
std::vector<std::string> dictionary_of(const std::vector<std::string>& corpus) {
  std::vector<std::string> d = {"=", "[", "]", "[[", "]]", "{", "}", ",", "\"", "'", "'''", "\"\"\"", ".", "#", "\n",
                                " = ", "nan", "inf", "-inf", "+inf", "-nan", "1e308", "1e309", "-1e308", "4.9e-324",
                                "0", "-0", "-1", "1", "2", "3", "9223372036854775807", "-9223372036854775808",
                                "18446744073709551616", "0x7fffffff", "1e-300", "true", "false", "[]", "{}",
                                "[0.0, 0.0]", "[0.0, 0.0, 0.0]", "[1, 2, 3, 4]", "\"\"", "\"../../x\"", "\"a/b\"",
                                "1979-05-27T07:32:00Z", "\xff\xfe", std::string("\0", 1)};
  std::set<std::string> words;
  for (const auto& text : corpus) {
    std::string w;
    for (char c : text) {
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
        w += c;
      } else {
        if (w.size() >= 2 && !std::isdigit(static_cast<unsigned char>(w[0]))) words.insert(w);
        w.clear();
      }
    }
  }
  d.insert(d.end(), words.begin(), words.end());
  return d;
}

// Overrides as `--set` gives them: sometimes one, from the dictionary.
std::vector<std::string> overrides_of(fuzz::Rng& rng, const std::vector<std::string>& dict) {
  std::vector<std::string> o;
  if (rng.chance(15)) {
    const std::string& k1 = dict[rng.below(dict.size())];
    const std::string& k2 = dict[rng.below(dict.size())];
    const std::string& v = dict[rng.below(dict.size())];
    o.push_back(k1 + (rng.chance(50) ? "." + k2 : "") + "=" + v);
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  long long inputs = 1000, only = -1;
  std::uint64_t seed = 1;
  fs::path findings = ".";
  std::vector<fs::path> roots;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "geosph_fuzz_case: %s needs a value\n", s.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (s == "--inputs") inputs = std::atoll(value().c_str());
    else if (s == "--seed") seed = std::strtoull(value().c_str(), nullptr, 10);
    else if (s == "--findings") findings = value();
    else if (s == "--only") only = std::atoll(value().c_str());
    else roots.emplace_back(s);
  }
  std::vector<std::string> corpus;
  for (const auto& r : roots) {
    if (fs::is_directory(r)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::recursive_directory_iterator(r))
        if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path());
      std::sort(files.begin(), files.end());  // the same order everywhere: inputs reproduce
      for (const auto& f : files) corpus.push_back(slurp(f));
    } else {
      corpus.push_back(slurp(r));
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "geosph_fuzz_case: no corpus (give case files or directories)\n");
    return 2;
  }
  const std::vector<std::string> dict = dictionary_of(corpus);
  long long accepted = 0, rejected = 0, found = 0;
  for (long long i = only >= 0 ? only : 0; i < (only >= 0 ? only + 1 : inputs); ++i) {
    fuzz::Rng rng(seed * 0x100000001b3ull + std::uint64_t(i) * 0x9e3779b97f4a7c15ull + 1);
    std::string text = corpus[std::size_t(i) % corpus.size()];
    fuzz::mutate(text, rng, dict, corpus);
    const std::vector<std::string> overrides = overrides_of(rng, dict);
    if (only >= 0) {
      std::cout << text;
      for (const auto& o : overrides) std::cout << "\n# --set " << o;
      std::cout << "\n";
    }
    std::string problem;
    try {
      const auto doc = config::Document::parse(text, "fuzz.toml", overrides);
      const scene::CaseSpec spec = scene::read_case(doc);
      (void)doc.dump_toml();
      ++accepted;
    } catch (const config::ConfigError&) {
      ++rejected;
    } catch (const std::invalid_argument&) {
      ++rejected;
    } catch (const std::logic_error& e) {
      problem = std::string("internal error (std::logic_error): ") + e.what();
    } catch (const std::exception& e) {
      problem = std::string("unexpected exception: ") + e.what();
    }
    if (!problem.empty()) {
      ++found;
      const fs::path out = findings / ("fuzz-case-" + std::to_string(i) + ".toml");
      std::ofstream(out, std::ios::binary) << text;
      std::fprintf(stderr, "finding: input %lld (%s): %s\n", i, out.string().c_str(), problem.c_str());
    }
  }
  std::printf("geosph_fuzz_case: %lld inputs from %zu files (seed %llu): %lld accepted, %lld rejected cleanly, "
              "%lld findings\n", only >= 0 ? 1 : inputs, corpus.size(), (unsigned long long)seed, accepted, rejected, found);
  return found ? 1 : 0;
}
