#pragma once
// Private (never installed): numpy's default random generator, reproduced bit for bit, so that a
// measure drawn here can be compared sample for sample with one written in Python with numpy
// (numpy.random.default_rng(seed): SeedSequence -> PCG64 -> Generator). Checked against numpy 1.24
// by tests/metrics/surface_distance.cpp.
//
// - SeedSequence(entropy).generate_state(): numpy's hashmix / mix pool of 4 32-bit words
//   (numpy/random/bit_generator.pyx, after M. O'Neill's seed_seq_fe).
// - PCG64: 128-bit LCG, multiplier 0x2360ED051FC65DA44385DF649FCCF645, XSL-RR 64-bit output of the
//   advanced state; seeded with state/increment from generate_state(4, uint64) as numpy does
//   (pcg_setseq_128_srandom_r).
// - Generator.random(): (next_uint64 >> 11) * 2^-53.
// - Generator.choice(len(p), size, p=p) with replacement: cdf = cumsum(p), cdf /= cdf[-1], one
//   random() per draw, cdf.searchsorted(u, side='right').
// - numpy.sum of a contiguous float64 array (pairwise summation within blocks of 8192 values),
//   needed to normalize weights exactly as numpy does.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace quadparam::internal {

__extension__ typedef unsigned __int128 uint128; // GCC / Clang: numpy's PCG64 uses the same type

//! numpy.random.SeedSequence(entropy).generate_state(n_words, numpy.uint64), for a non-negative
//! integer entropy given as its little-endian 32-bit words (empty or {0} for 0); no spawn key.
std::vector<std::uint64_t> seed_sequence_state(std::span<const std::uint32_t> entropy, std::size_t n_words);

//! The little-endian 32-bit words of the non-negative integer value (numpy's coercion of an int
//! entropy: {0} for 0).
std::vector<std::uint32_t> entropy_words(uint128 value);

//! numpy's PCG64 bit generator and the Generator methods the measures use.
class NumpyPcg64 {
public:
  //! The generator of numpy.random.default_rng(seed) (entropy: the integer seed).
  explicit NumpyPcg64(uint128 seed);
  //! The generator numpy builds from the words of SeedSequence(entropy).generate_state(4, uint64).
  static NumpyPcg64 from_seed_state(std::span<const std::uint64_t, 4> words);

  //! bit_generator.random_raw(): the next 64 random bits.
  std::uint64_t next_uint64();
  //! Generator.random(): a double in [0, 1) on the 2^-53 grid.
  double random() { return static_cast<double>(next_uint64() >> 11) * (1.0 / 9007199254740992.0); }

  //! bit_generator.state['state']['state'] and ['inc'].
  uint128 state() const { return state_; }
  uint128 increment() const { return inc_; }

private:
  NumpyPcg64() = default;
  void step() { state_ = state_ * multiplier() + inc_; }
  static uint128 multiplier() {
    return (static_cast<uint128>(0x2360ED051FC65DA4ULL) << 64) | 0x4385DF649FCCF645ULL;
  }
  uint128 state_ = 0;
  uint128 inc_ = 0;
};

//! Generator.choice(p.size(), size=n, p=p) (replace=True): the indices drawn. numpy's own checks on
//! p (non-negative, summing to 1) are the caller's business; here cdf is cumsum(p) / its last value.
//! \pre p non-empty with a positive finite sum
std::vector<std::size_t> numpy_choice(NumpyPcg64& rng, std::span<const double> p, std::size_t n);

//! numpy.sum of a contiguous float64 array, same rounding (pairwise within blocks of 8192).
double numpy_sum(std::span<const double> a);

} // namespace quadparam::internal
