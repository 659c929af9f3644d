// K-means' building blocks (kmeans.cpp): fixed row blocks and their parallel loops, the random
// numbers, and the GEMM distances from a block of rows to the centres. Private to src/codec/.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "codec/openblas.hpp"

namespace mocapz::codec::kmeans_blocks {

// Rows per parallel block. Fixed: block boundaries (and so every GEMM's shape and every
// partial result) never depend on the thread count.
constexpr std::size_t kBlockRows = 256;

inline std::size_t block_count(std::size_t n) { return (n + kBlockRows - 1) / kBlockRows; }

// Runs body(block_index) for every block, in parallel; the simple_partitioner with grain 1
// over block indices keeps the work units fixed.
template <class Body>
void for_each_block(std::size_t blocks, const Body& body, std::size_t first = 0) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(first, blocks, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t b = r.begin(); b != r.end(); ++b) body(b);
                    },
                    tbb::simple_partitioner());
}

// Runs body(c) for every cluster c < k, in parallel, one cluster per work unit: what each
// cluster gets is computed by one thread, serially.
template <class Body>
void for_each_cluster(int k, const Body& body, int first = 0) {
  tbb::parallel_for(tbb::blocked_range<int>(first, k, 1),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int c = r.begin(); c != r.end(); ++c) body(c);
                    },
                    tbb::simple_partitioner());
}

// Platform-independent random numbers: std::mt19937_64's raw sequence is fixed by the
// standard; the mapping to ranges is ours.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [0, bound), bound >= 1: modulo with rejection of the biased top range.
  std::uint64_t below(std::uint64_t bound) {
    const std::uint64_t threshold = (0 - bound) % bound;  // 2^64 mod bound
    for (;;) {
      const std::uint64_t r = engine_();
      if (r >= threshold) return r % bound;
    }
  }

 private:
  std::mt19937_64 engine_;
};

// Centres prepared for the GEMM: shifted by `shift` (to limit cancellation in
// |x|² − 2x·c + |c|²), rounded to float, with their squared norms.
struct GemmCentres {
  std::vector<float> shifted;  // k × d
  std::vector<float> norm2;    // k
  int k = 0;
};

inline GemmCentres prepare_centres(const double* centres, int k, int d, const std::vector<float>& shift) {
  GemmCentres g;
  g.k = k;
  g.shifted.resize(static_cast<std::size_t>(k) * d);
  g.norm2.resize(k);
  for (int c = 0; c < k; ++c) {
    double s = 0.0;
    for (int j = 0; j < d; ++j) {
      const std::size_t at = static_cast<std::size_t>(c) * d + j;
      const float v = static_cast<float>(centres[at] - shift[j]);
      g.shifted[at] = v;
      s += static_cast<double>(v) * v;
    }
    g.norm2[c] = static_cast<float>(s);
  }
  return g;
}

// Copies `rows` rows (row r is source(r)) into `out` shifted by `shift`; row norms to norm2.
template <class Source>
void gather_shifted(const Source& source, std::size_t rows, int d, const std::vector<float>& shift,
                    float* out, float* norm2) {
  for (std::size_t r = 0; r < rows; ++r) {
    const float* x = source(r);
    float* o = out + r * d;
    double s = 0.0;
    for (int j = 0; j < d; ++j) {
      const float v = x[j] - shift[j];
      o[j] = v;
      s += static_cast<double>(v) * v;
    }
    norm2[r] = static_cast<float>(s);
  }
}

// Squared distances (rows × k, row-major, clamped >= 0) from `rows` shifted rows to the
// centres: |x|² + |c|² − 2·x·c with the products from one sgemm.
inline void block_distances(const float* x, const float* x_norm2, std::size_t rows, int d,
                     const GemmCentres& centres, float* out) {
  const int k = centres.k;
  openblas::sgemm(openblas::kRowMajor, openblas::kNoTrans, openblas::kTrans, static_cast<int>(rows), k, d, 1.0f, x, d,
                  centres.shifted.data(), d, 0.0f, out, k);
  for (std::size_t r = 0; r < rows; ++r) {
    float* o = out + r * k;
    for (int c = 0; c < k; ++c) {
      const float v = x_norm2[r] + centres.norm2[c] - 2.0f * o[c];
      o[c] = v > 0.0f ? v : 0.0f;
    }
  }
}

}  // namespace mocapz::codec::kmeans_blocks
