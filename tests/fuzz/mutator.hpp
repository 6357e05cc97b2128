#pragma once
// A small, deterministic mutation engine for the fuzz harnesses (issue 26): byte edits, spans
// cut or repeated, tokens of a dictionary inserted or swapped in, and splices of two inputs.
// Deterministic from its seed, so a finding is reproduced by the input number the harness
// prints. (libFuzzer would need every library rebuilt with clang; this runs in any build,
// sanitized or not, and in CI.)
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace geosph::fuzz {

/// xorshift64*: fast, good enough to pick mutations, reproducible across platforms.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed ? seed : 0x9e3779b97f4a7c15ull) {}
  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 2685821657736338717ull;
  }
  /// Uniform in [0, n) (n > 0).
  std::size_t below(std::size_t n) { return std::size_t(next() % std::uint64_t(n)); }
  bool chance(int percent) { return below(100) < std::size_t(percent); }

 private:
  std::uint64_t s_;
};

/// Applies 1-4 mutations to `s` (in place). `dictionary`: tokens worth inserting (syntax, key
/// names, extreme numbers); `others`: inputs to splice from.
inline void mutate(std::string& s, Rng& rng, const std::vector<std::string>& dictionary,
                   const std::vector<std::string>& others) {
  const int count = 1 + int(rng.below(4));
  for (int m = 0; m < count; ++m) {
    const std::size_t at = s.empty() ? 0 : rng.below(s.size() + 1);
    switch (rng.below(9)) {
      case 0:  // flip a bit
        if (!s.empty()) s[rng.below(s.size())] ^= char(1u << rng.below(8));
        break;
      case 1:  // a random byte
        s.insert(s.begin() + std::ptrdiff_t(at), char(rng.below(256)));
        break;
      case 2: {  // cut a span
        if (s.empty()) break;
        const std::size_t len = 1 + rng.below(std::min<std::size_t>(s.size() - std::min(at, s.size() - 1), 64));
        s.erase(std::min(at, s.size() - 1), len);
        break;
      }
      case 3: {  // repeat a span
        if (s.empty()) break;
        const std::size_t from = rng.below(s.size());
        const std::size_t len = 1 + rng.below(std::min<std::size_t>(s.size() - from, 128));
        s.insert(at, s.substr(from, len));
        break;
      }
      case 4:
      case 5:  // insert a token
        if (!dictionary.empty()) s.insert(at, dictionary[rng.below(dictionary.size())]);
        break;
      case 6: {  // replace the token-like run at `at` (a number, a word) by a dictionary token
        if (s.empty() || dictionary.empty()) break;
        std::size_t b = std::min(at, s.size() - 1), e = b;
        auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' || c == '+'; };
        while (b > 0 && word(s[b - 1])) --b;
        while (e < s.size() && word(s[e])) ++e;
        s.replace(b, e - b, dictionary[rng.below(dictionary.size())]);
        break;
      }
      case 7: {  // splice: our head, another input's tail
        if (others.empty()) break;
        const std::string& o = others[rng.below(others.size())];
        s = s.substr(0, at) + o.substr(o.empty() ? 0 : rng.below(o.size()));
        break;
      }
      default: {  // duplicate or drop a whole line
        if (s.empty()) break;
        const std::size_t b = s.rfind('\n', std::min(at, s.size() - 1));
        const std::size_t start = b == std::string::npos ? 0 : b + 1;
        const std::size_t end = s.find('\n', start);
        const std::string line = s.substr(start, end == std::string::npos ? std::string::npos : end - start + 1);
        if (rng.chance(50)) s.insert(start, line);
        else s.erase(start, line.size());
      }
    }
  }
  if (s.size() > (1u << 20)) s.resize(1u << 20);  // splices and repeats must not grow without bound
}

}  // namespace geosph::fuzz
