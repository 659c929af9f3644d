// The writers' numbers (AMC, BVH, CSV): each with a motion's significant digits as %g writes
// them, or the shortest exact text; and a row of them at once, eight at a time in AVX2 lanes
// (write_numbers), the same text (docs/PIPELINE.md "The writers' numbers eight at a time").
#include "mocap/text_reader.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mocap/simd_target.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define MOCAPZ_X86 1
#endif

namespace mocapz {

void append_number(std::string& out, double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, result.ptr);
}

namespace {

// "00" "01" … "99": a number's digits two at a time.
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839404142434445464748495051525354"
    "555657585960616263646566676869707172737475767778798081828384858687888990919293949596979899";

// 10^k, k in [0, 22]: exact doubles.
constexpr double kExactPowers[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                     1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// What std::to_chars(general, digits) writes for v, 4x faster, where the answer is certain:
// 1 <= digits <= 15, v normal, 10^(digits-1-e) exact (e = v's decimal exponent), and
// v·10^(digits-1-e) not within its own rounding error of a tie. nullptr otherwise (the caller
// asks to_chars). Writes into `buf` (kNumberChars), returns the end.
char* general_digits(char* buf, double v, int digits) {
  if (digits < 1 || digits > 15) return nullptr;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const int binary_exponent = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  if (binary_exponent == -1023 || binary_exponent == 1024) return nullptr;  // 0, subnormal, inf, NaN
  const double a = std::abs(v);
  // floor(binary_exponent·log10 2) (exact for |exponent| < 1650): the decimal exponent or
  // one less; the scaled value's range says which.
  int e = (binary_exponent * 78913) >> 18;
  int k = digits - 1 - e;
  if (k < 1 || k > 22) return nullptr;
  const double high = kExactPowers[digits];
  double x = a * kExactPowers[k];
  if (x >= high) {
    x = a * kExactPowers[--k];
    ++e;
  }
  // (A product rounded up onto 10^digits leaves, one power down, a value rounded just below
  // 10^(digits-1): to_chars decides that one.)
  if (x < kExactPowers[digits - 1]) return nullptr;
  // x < 10^15 < 2^53: its integer part and fraction are exact; the product's rounding is
  // within x·2^-53 of the true a·10^k, so a fraction that far from 1/2 rounds the same way.
  auto m = static_cast<std::uint64_t>(x);
  const double fraction = x - static_cast<double>(m);
  if (std::abs(fraction - 0.5) <= x * 0x1p-52) return nullptr;
  m += fraction > 0.5;
  if (static_cast<double>(m) >= high) m /= 10, ++e;  // 9.9999996 → 10.0000
  // The digits two at a time (m < 10^15); up to 8 as two independent halves of 4. '0's
  // after them: the fixed-width copies below read past the digits kept.
  char digit_buffer[32];
  std::memset(digit_buffer + 8, '0', 24);
  const char* digit_text = digit_buffer;
  int kept = digits;  // trailing zeros go (to_chars' general form without '#')
  if (digits <= 8) {
    const auto m32 = static_cast<std::uint32_t>(m), high4 = m32 / 10000, low4 = m32 % 10000;
    std::memcpy(digit_buffer, kDigitPairs + 2 * (high4 / 100), 2);
    std::memcpy(digit_buffer + 2, kDigitPairs + 2 * (high4 % 100), 2);
    std::memcpy(digit_buffer + 4, kDigitPairs + 2 * (low4 / 100), 2);
    std::memcpy(digit_buffer + 6, kDigitPairs + 2 * (low4 % 100), 2);
    digit_text += 8 - digits;
    // Trailing '0's without a loop (its exits mispredict): in the 8 digits as one
    // little-endian word, the last digits are the high bytes; '0' ^ '0' is a zero byte.
    if constexpr (std::endian::native == std::endian::little) {
      std::uint64_t word = 0;
      std::memcpy(&word, digit_buffer, sizeof word);
      const int zeros = std::countl_zero(word ^ 0x3030303030303030u) / 8;  // 8 only when m = 0 (not here)
      kept = digits - std::min(zeros, digits - 1);
    }
  } else {
    int left = digits;
    for (; left >= 2; left -= 2, m /= 100) std::memcpy(digit_buffer + left - 2, kDigitPairs + 2 * (m % 100), 2);
    if (left == 1) digit_buffer[0] = static_cast<char>('0' + m);
  }
  while (kept > 1 && digit_text[kept - 1] == '0') --kept;  // (done above on little-endian machines, ≤ 8 digits)
  char* p = buf;
  *p = '-';
  p += v < 0;
  // Fixed form in copies of one width (16 bytes, past the end within kNumberChars): the
  // lengths of a number's parts vary from number to number, and copies of their own length
  // branched on each (a 546-frame BVH motion's 72,072 numbers: 1.35 → 1.13 ms).
  if (e >= -4 && e < 0) {  // "0.", −e−1 zeros, the digits
    std::memcpy(p, "0.00000000000000", 16);
    p += 1 - e;
    std::memcpy(p, digit_text, 16);
    return p + kept;
  }
  if (e >= 0 && e < digits) {  // the integer digits, then '.' and the rest when any are kept
    std::memcpy(p, digit_text, 16);
    p[e + 1] = '.';
    std::memcpy(p + e + 2, digit_text + e + 1, 16);
    const int fraction = kept - e - 1;
    return p + e + 1 + (fraction > 0 ? fraction + 1 : 0);
  }
  *p++ = digit_text[0];  // scientific
  if (kept > 1) {
    *p++ = '.';
    std::memcpy(p, digit_text + 1, static_cast<std::size_t>(kept - 1));
    p += kept - 1;
  }
  *p++ = 'e';
  *p++ = e < 0 ? '-' : '+';
  const int magnitude = std::abs(e);
  if (magnitude >= 100) *p++ = static_cast<char>('0' + magnitude / 100);
  *p++ = static_cast<char>('0' + magnitude / 10 % 10);
  *p++ = static_cast<char>('0' + magnitude % 10);
  return p;
}

}  // namespace

char* write_number(char* p, double v, int significant_digits) {
  // ±0, as to_chars writes it in either form ("0", "-0"): 5,460 of a 546-frame BVH motion's
  // 72,072 numbers, each a to_chars call (≈ 180 instructions) that general_digits declines.
  if (v == 0) {
    *p = '-';
    p += std::signbit(v);
    *p = '0';
    return p + 1;
  }
  if (significant_digits <= 0) return std::to_chars(p, p + kNumberChars, v).ptr;
  if (char* end = general_digits(p, v, significant_digits)) return end;
  return std::to_chars(p, p + kNumberChars, v, std::chars_format::general, significant_digits).ptr;
}

void append_number(std::string& out, double v, int significant_digits) {
  char buf[kNumberChars];
  out.append(buf, write_number(buf, v, significant_digits));
}

namespace {

// Each number as write_number writes it, followed by `separator`; its end (before the
// separator) in `ends`, when given, as an offset from `begin`.
char* write_numbers_scalar(char* p, const double* v, std::size_t n, int significant_digits, char separator,
                           const char* begin, std::uint32_t* ends) {
  for (std::size_t i = 0; i < n; ++i) {
    p = write_number(p, v[i], significant_digits);
    if (ends) ends[i] = static_cast<std::uint32_t>(p - begin);
    *p++ = separator;
  }
  return p;
}

#ifdef MOCAPZ_X86
// general_digits' fixed forms (decimal exponent −4 ≤ e ≤ 7, up to 8 digits) as one byte
// shuffle of [the digits, zeros, '.', '0'] chosen by e — "0." and −e−1 zeros before the
// digits, or '.' after the first e+1 of them — and each form's length by the digits kept.
struct FixedForms {
  alignas(16) std::uint8_t shuffle[12][16];
  std::uint8_t length[12][9];  // [e + 4][digits kept]
};

constexpr FixedForms make_fixed_forms() {
  FixedForms f{};
  for (int e = -4; e <= 7; ++e) {
    const int zeros = -e - 1;
    for (int j = 0; j < 16; ++j)
      f.shuffle[e + 4][j] = static_cast<std::uint8_t>(e >= 0 ? (j <= e ? j : j == e + 1 ? 14 : j - 1)
                                                             : (j == 1 ? 14 : j < 2 + zeros ? 15 : j - 2 - zeros));
    for (int kept = 0; kept <= 8; ++kept)
      f.length[e + 4][kept] = static_cast<std::uint8_t>(e < 0 ? 1 - e + kept : e + 1 + (kept > e + 1 ? kept - e : 0));
  }
  return f;
}
constexpr FixedForms kFixedForms = make_fixed_forms();

// Eight numbers' digits: each lane's text (its digits in ASCII, the first in the lowest byte)
// and decimal exponent; by bit, whether it takes a fixed form here, and its sign.
struct EightNumbers {
  alignas(32) std::uint64_t text[8];
  alignas(32) std::int64_t exponent[8];
  int fixed = 0, negative = 0;
};

// general_digits' steps for v[0..4) in the lanes `first`.. of `out`: each lane the same double
// arithmetic, so the same digits. ±0 is the digit '0' with e = 0 ("0", "-0"). 1 <= digits <= 8.
[[gnu::target("avx2"), gnu::always_inline]] inline void four_numbers(const double* v, int digits, EightNumbers& out,
                                                                    int first) {
  const __m256d high = _mm256_set1_pd(kExactPowers[digits]), low = _mm256_set1_pd(kExactPowers[digits - 1]);
  const __m256d magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffff));
  const __m256i last_digit = _mm256_set1_epi64x(digits - 1), one = _mm256_set1_epi64x(1);
  const __m256d value = _mm256_loadu_pd(v);
  const __m256d a = _mm256_and_pd(value, magnitude);
  const __m256i biased = _mm256_srli_epi64(_mm256_castpd_si256(a), 52);
  // floor((biased − 1023)·78913 / 2^18), kept non-negative for a logical shift by 400·2^18.
  __m256i e = _mm256_sub_epi64(_mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epu32(biased, _mm256_set1_epi64x(78913)),
                                                                 _mm256_set1_epi64x((400 << 18) - 1023 * 78913)),
                                                18),
                               _mm256_set1_epi64x(400));
  const __m256i k = _mm256_sub_epi64(last_digit, e);
  __m256i ok = _mm256_and_si256(_mm256_cmpgt_epi64(k, _mm256_setzero_si256()), _mm256_cmpgt_epi64(_mm256_set1_epi64x(23), k));
  ok = _mm256_andnot_si256(_mm256_cmpeq_epi64(biased, _mm256_setzero_si256()), ok);     // 0, subnormal
  ok = _mm256_andnot_si256(_mm256_cmpeq_epi64(biased, _mm256_set1_epi64x(0x7ff)), ok);  // inf, NaN
  const __m256i power = _mm256_blendv_epi8(one, k, ok);
  const __m256d up = _mm256_mul_pd(a, _mm256_i64gather_pd(kExactPowers, power, 8));
  const __m256d over = _mm256_cmp_pd(up, high, _CMP_GE_OQ);
  const __m256d down = _mm256_mul_pd(a, _mm256_i64gather_pd(kExactPowers, _mm256_sub_epi64(power, one), 8));
  const __m256d x = _mm256_blendv_pd(up, down, over);
  e = _mm256_sub_epi64(e, _mm256_castpd_si256(over));
  ok = _mm256_and_si256(ok, _mm256_castpd_si256(_mm256_cmp_pd(x, low, _CMP_GE_OQ)));
  __m256d m = _mm256_round_pd(x, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  const __m256d fraction = _mm256_sub_pd(x, m);
  const __m256d from_tie = _mm256_and_pd(_mm256_sub_pd(fraction, _mm256_set1_pd(0.5)), magnitude);
  ok = _mm256_andnot_si256(_mm256_castpd_si256(_mm256_cmp_pd(from_tie, _mm256_mul_pd(x, _mm256_set1_pd(0x1p-52)), _CMP_LE_OQ)), ok);
  m = _mm256_add_pd(m, _mm256_and_pd(_mm256_cmp_pd(fraction, _mm256_set1_pd(0.5), _CMP_GT_OQ), _mm256_set1_pd(1.0)));
  const __m256d carried = _mm256_cmp_pd(m, high, _CMP_GE_OQ);  // 9.9999996 → 10.0000
  m = _mm256_blendv_pd(m, low, carried);
  e = _mm256_sub_epi64(e, _mm256_castpd_si256(carried));
  const __m256d zero = _mm256_cmp_pd(a, _mm256_setzero_pd(), _CMP_EQ_OQ);
  m = _mm256_andnot_pd(zero, m);
  e = _mm256_andnot_si256(_mm256_castpd_si256(zero), e);
  ok = _mm256_or_si256(ok, _mm256_castpd_si256(zero));
  ok = _mm256_and_si256(ok, _mm256_and_si256(_mm256_cmpgt_epi64(e, _mm256_set1_epi64x(-5)),
                                             _mm256_cmpgt_epi64(_mm256_add_epi64(last_digit, one), e)));
  // m (< 10^8) as 8 digits: halves of four in 32-bit lanes, pairs in 16-bit lanes, digits in
  // bytes (each division a multiplication, exact in its range); then the leading zeros of a
  // shorter m shifted out.
  const __m256i m64 = _mm256_cvtepu32_epi64(_mm256_cvttpd_epi32(m));
  const __m256i fours = _mm256_srli_epi64(_mm256_mul_epu32(m64, _mm256_set1_epi64x(0xD1B71759)), 45);
  const __m256i halves =
      _mm256_or_si256(fours, _mm256_slli_epi64(_mm256_sub_epi64(m64, _mm256_mul_epu32(fours, _mm256_set1_epi64x(10000))), 32));
  const __m256i hundreds = _mm256_srli_epi32(_mm256_mullo_epi32(halves, _mm256_set1_epi32(5243)), 19);
  const __m256i pairs = _mm256_or_si256(
      hundreds, _mm256_slli_epi32(_mm256_sub_epi32(halves, _mm256_mullo_epi32(hundreds, _mm256_set1_epi32(100))), 16));
  const __m256i tens = _mm256_mulhi_epu16(pairs, _mm256_set1_epi16(6554));
  const __m256i bytes =
      _mm256_or_si256(tens, _mm256_slli_epi16(_mm256_sub_epi16(pairs, _mm256_mullo_epi16(tens, _mm256_set1_epi16(10))), 8));
  const __m256i text = _mm256_srl_epi64(_mm256_add_epi8(bytes, _mm256_set1_epi8('0')), _mm_cvtsi32_si128(8 * (8 - digits)));
  _mm256_store_si256(reinterpret_cast<__m256i*>(out.text + first), text);
  _mm256_store_si256(reinterpret_cast<__m256i*>(out.exponent + first), e);
  out.fixed |= _mm256_movemask_pd(_mm256_castsi256_pd(ok)) << first;
  out.negative |= _mm256_movemask_pd(value) << first;
}

// Eight numbers a step, as two independent chains of four (one chain's latency left most of
// the core idle: 1.4× slower); each written by a shuffle of its digits and a table's length,
// no branch on its form. A lane general_digits would decline, or in scientific form (3 % of
// a BVH motion's), is written by write_number.
[[gnu::target("avx2")]] char* write_numbers_avx2(char* p, const double* v, std::size_t n, int digits, char separator,
                                                 const char* begin, std::uint32_t* ends) {
  const std::uint64_t digit_bytes = digits == 8 ? ~std::uint64_t(0) : (std::uint64_t(1) << (8 * digits)) - 1;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    EightNumbers eight;
    four_numbers(v + i, digits, eight, 0);
    four_numbers(v + i + 4, digits, eight, 4);
    for (int lane = 0; lane < 8; ++lane) {
      if (!(eight.fixed >> lane & 1)) {
        p = write_number(p, v[i + lane], digits);
      } else {
        *p = '-';
        p += eight.negative >> lane & 1;
        const int form = static_cast<int>(eight.exponent[lane]) + 4;
        const __m128i source = _mm_set_epi64x(0x302E000000000000, static_cast<long long>(eight.text[lane]));  // '.' 14, '0' 15
        const __m128i shuffle = _mm_load_si128(reinterpret_cast<const __m128i*>(kFixedForms.shuffle[form]));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm_shuffle_epi8(source, shuffle));
        // The digits kept: up to the last that is not '0' (a zero byte after the XOR).
        const std::uint64_t significant = (eight.text[lane] ^ 0x3030303030303030u) & digit_bytes;
        p += kFixedForms.length[form][(71 - std::countl_zero(significant)) >> 3];
      }
      if (ends) ends[i + lane] = static_cast<std::uint32_t>(p - begin);
      *p++ = separator;
    }
  }
  return write_numbers_scalar(p, v + i, n - i, digits, separator, begin, ends ? ends + i : nullptr);
}
#endif

}  // namespace

char* write_numbers(char* p, const double* v, std::size_t n, int significant_digits, char separator, std::uint32_t* ends) {
#ifdef MOCAPZ_X86
  if (significant_digits >= 1 && significant_digits <= 8 && has_avx2(active_simd_target()))
    return write_numbers_avx2(p, v, n, significant_digits, separator, p, ends);
#endif
  return write_numbers_scalar(p, v, n, significant_digits, separator, p, ends);
}

}  // namespace mocapz
