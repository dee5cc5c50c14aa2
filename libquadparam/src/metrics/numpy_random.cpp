// numpy's default random generator (SeedSequence, PCG64, Generator.random / choice) and numpy.sum's
// pairwise summation, bit for bit. Based on numpy/random/bit_generator.pyx (SeedSequence, after
// M. O'Neill's seed_seq_fe), numpy/random/src/pcg64/pcg64.h (PCG64, M. O'Neill's PCG family),
// numpy/random/_generator.pyx (random, choice) and numpy/core/src/umath/loops_utils.h.src
// (pairwise_sum). Integer arithmetic only except where numpy itself uses doubles.
#include "metrics/numpy_random.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cassert>

namespace quadparam::internal {

namespace {

constexpr std::uint32_t init_a = 0x43b0d7e5, mult_a = 0x931e8875;
constexpr std::uint32_t init_b = 0x8b51f9dd, mult_b = 0x58f38ded;
constexpr std::uint32_t mix_mult_l = 0xca01f9dd, mix_mult_r = 0x4973f715;
constexpr int xshift = 16;
constexpr std::size_t pool_size = 4;

std::uint32_t hashmix(std::uint32_t value, std::uint32_t& hash_const) {
  value ^= hash_const;
  hash_const *= mult_a;
  value *= hash_const;
  value ^= value >> xshift;
  return value;
}

std::uint32_t mix(std::uint32_t x, std::uint32_t y) {
  std::uint32_t r = mix_mult_l * x - mix_mult_r * y;
  r ^= r >> xshift;
  return r;
}

// numpy's DOUBLE_pairwise_sum (PW_BLOCKSIZE 128, unrolled by 8).
double pairwise_sum(const double* a, std::size_t n) {
  if (n < 8) {
    double res = 0.;
    for (std::size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

} // namespace

std::vector<std::uint32_t> entropy_words(uint128 value) {
  std::vector<std::uint32_t> w;
  do {
    w.push_back(static_cast<std::uint32_t>(value));
    value >>= 32;
  } while (value != 0);
  return w;
}

std::vector<std::uint64_t> seed_sequence_state(std::span<const std::uint32_t> entropy, std::size_t n_words) {
  // mix_entropy(): the pool, then every word mixed into every other, then entropy beyond the pool.
  std::array<std::uint32_t, pool_size> pool{};
  std::uint32_t hash_const = init_a;
  for (std::size_t i = 0; i < pool_size; ++i) pool[i] = hashmix(i < entropy.size() ? entropy[i] : 0u, hash_const);
  for (std::size_t src = 0; src < pool_size; ++src)
    for (std::size_t dst = 0; dst < pool_size; ++dst)
      if (src != dst) pool[dst] = mix(pool[dst], hashmix(pool[src], hash_const));
  for (std::size_t src = pool_size; src < entropy.size(); ++src)
    for (std::size_t dst = 0; dst < pool_size; ++dst) pool[dst] = mix(pool[dst], hashmix(entropy[src], hash_const));
  // generate_state(): 32-bit words cycling over the pool, viewed as little-endian uint64.
  std::vector<std::uint64_t> out(n_words);
  hash_const = init_b;
  for (std::size_t i = 0; i < 2 * n_words; ++i) {
    std::uint32_t v = pool[i % pool_size];
    v ^= hash_const;
    hash_const *= mult_b;
    v *= hash_const;
    v ^= v >> xshift;
    out[i / 2] |= static_cast<std::uint64_t>(v) << (32 * (i % 2));
  }
  return out;
}

NumpyPcg64::NumpyPcg64(uint128 seed) {
  const std::vector<std::uint32_t> entropy = entropy_words(seed);
  const std::vector<std::uint64_t> s = seed_sequence_state(entropy, 4);
  *this = from_seed_state(std::span<const std::uint64_t, 4>(s.data(), 4));
}

NumpyPcg64 NumpyPcg64::from_seed_state(std::span<const std::uint64_t, 4> words) {
  // pcg64_set_seed(): initstate = words[0]:words[1], initseq = words[2]:words[3] (high:low), then
  // pcg_setseq_128_srandom_r().
  const uint128 init_state = (static_cast<uint128>(words[0]) << 64) | words[1];
  const uint128 init_seq = (static_cast<uint128>(words[2]) << 64) | words[3];
  NumpyPcg64 g;
  g.state_ = 0;
  g.inc_ = (init_seq << 1) | 1u;
  g.step();
  g.state_ += init_state;
  g.step();
  return g;
}

std::uint64_t NumpyPcg64::next_uint64() {
  step();
  const auto x = static_cast<std::uint64_t>(state_ >> 64) ^ static_cast<std::uint64_t>(state_);
  const unsigned rot = static_cast<unsigned>(state_ >> 122);
  return (x >> rot) | (x << ((64u - rot) & 63u));
}

std::vector<std::size_t> numpy_choice(NumpyPcg64& rng, std::span<const double> p, std::size_t n) {
  assert(!p.empty());
  std::vector<double> cdf(p.size());
  double acc = 0;
  for (std::size_t i = 0; i < p.size(); ++i) cdf[i] = acc += p[i]; // cumsum: sequential
  const double last = cdf.back();
  for (double& c : cdf) c /= last;
  // The uniforms in stream order, then their searches (independent: in parallel).
  std::vector<double> u(n);
  for (double& x : u) x = rng.random();
  std::vector<std::size_t> idx(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const auto k = static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), u[i]) - cdf.begin()); // side='right'
      idx[i] = std::min(k, cdf.size() - 1); // k < size whenever the precondition holds (cdf.back() == 1 > u)
    }
  });
  return idx;
}

double numpy_sum(std::span<const double> a) {
  // The reduction starts from the identity and adds each buffer-sized block's pairwise sum.
  constexpr std::size_t block = 8192;
  double res = 0.;
  for (std::size_t i = 0; i < a.size(); i += block) res += pairwise_sum(a.data() + i, std::min(block, a.size() - i));
  return res;
}

} // namespace quadparam::internal
