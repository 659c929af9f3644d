// The lane decoder (src/codec/markers_lanes.cpp) promises each lane the scalar decoder's bits.
// Held here three ways: mocap/lane_math.hpp's every operation against Eigen's own bits (the
// scalar decoder is Eigen code); the lane trigonometry and rounding against the double
// versions lane by lane, special values included; and the whole bone solve, every SIMD target
// forced in turn, on every layout the suite knows (BVH exporters' layouts, ASF bones that
// translate and stretch) and on random valid skeletons — the cases the lanes hand back to the
// scalar code (constant rotation channels, repeated axes, ASF `l`) included.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "codec/basis_product.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "layout_motions.hpp"
#include "mocap/lane_math.hpp"
#include "mocap/portable_trig.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::lane_math;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

Mat3<double> from_eigen(const Eigen::Matrix3d& e) {
  Mat3<double> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = e(r, c);
  return m;
}
// Counts entries whose bits differ.
int differences(const Mat3<double>& m, const Eigen::Matrix3d& e) {
  int n = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) n += !same_bits(m(r, c), e(r, c));
  return n;
}
int differences(const Vec3<double>& v, const Eigen::Vector3d& e) {
  return !same_bits(v.x, e.x()) + !same_bits(v.y, e.y()) + !same_bits(v.z, e.z());
}

}  // namespace

TEST(LaneMath, EveryOperationHasEigensBits) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  std::uniform_int_distribution<int> exponent(-20, 20);
  auto value = [&] { return std::ldexp(u(rng), exponent(rng)); };
  int wrong = 0;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Matrix3d a, b;
    for (int k = 0; k < 9; ++k) a.data()[k] = value(), b.data()[k] = value();
    const Eigen::Vector3d v(value(), value(), value()), w(value(), value(), value());
    const Mat3<double> la = from_eigen(a), lb = from_eigen(b);
    const Vec3<double> lv{v.x(), v.y(), v.z()}, lw{w.x(), w.y(), w.z()};
    wrong += differences(la * lb, a * b) + differences(la * lv, a * v);
    wrong += differences(transposed_times(la, lb), a.transpose() * b) + differences(transposed_times(la, lv), a.transpose() * v);
    wrong += differences(times_transposed(la, lb), a * b.transpose());
    wrong += !same_bits(trace(la), a.trace()) + !same_bits(sum_of_products(la, lb), a.cwiseProduct(b).sum());
    wrong += !same_bits(dot(lv, lw), v.dot(w)) + !same_bits(squared_norm(lv), v.squaredNorm());
    wrong += differences(cross(lv, lw), v.cross(w));
    const Eigen::Quaterniond p(value(), value(), value(), value()), q(value(), value(), value(), value());
    const Quat<double> lp{p.x(), p.y(), p.z(), p.w()}, lq{q.x(), q.y(), q.z(), q.w()};
    const Quat<double> pq = lp * lq, n = normalized(lp);
    const Eigen::Quaterniond epq = p * q, en = p.normalized();
    wrong += differences(Vec3<double>{pq.x, pq.y, pq.z}, epq.vec()) + !same_bits(pq.w, epq.w());
    wrong += differences(Vec3<double>{n.x, n.y, n.z}, en.vec()) + !same_bits(n.w, en.w());
    wrong += differences(rotation_matrix(n), en.toRotationMatrix());
    // A rotation (any angle: negative traces take Eigen's other branches) and back.
    const Eigen::Matrix3d r = en.toRotationMatrix();
    const Quat<double> back = quaternion_of(from_eigen(r));
    const Eigen::Quaterniond eback(r);
    wrong += differences(Vec3<double>{back.x, back.y, back.z}, eback.vec()) + !same_bits(back.w, eback.w());
  }
  EXPECT_EQ(wrong, 0);
}

TEST(LaneMath, LanesComputeTheDoublesBitsTrigonometryAndRoundingIncluded) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> exponent(-40, 12);
  std::vector<double> args = {0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 1.5, -2.5, 90.0, -90.0, 180.0, 270.0, -360.0,
                              1e-300, -1e-300, 4503599627370496.0, -4503599627370497.0, 1e15, 0.66, 2.41421356237309504880};
  for (int i = 0; i < 200000; ++i) args.push_back(std::ldexp(u(rng), exponent(rng)));
  int wrong = 0;
  for (std::size_t i = 0; i + kLanes <= args.size(); i += kLanes) {
    Lanes x, y;
    for (int l = 0; l < kLanes; ++l) x.set(l, args[i + l]), y.set(l, args[(i + l + 7) % args.size()]);
    const Lanes at = portable::atan2(y, x), as = portable::asin(x), re = round_to_even(x), fl = floor(x);
    Lanes s, c;
    portable::sincos_degrees(x * 400.0, s, c);
    for (int l = 0; l < kLanes; ++l) {
      double ss, cc;
      portable::sincos_degrees(args[i + l] * 400.0, ss, cc);
      wrong += !same_bits(at[l], portable::atan2(y[l], x[l])) + !same_bits(as[l], portable::asin(x[l]));
      wrong += !same_bits(re[l], std::nearbyint(x[l])) + !same_bits(fl[l], std::floor(x[l]));
      wrong += !same_bits(s[l], ss) + !same_bits(c[l], cc);
    }
  }
  EXPECT_EQ(wrong, 0);
}

namespace {

// Encodes `motion` alone and decodes it on every SIMD target; the targets' bits must agree.
void expect_every_target_agrees(const std::string& name, const Motion& motion, int& decoded) {
  const codec::CodecSettings settings;
  codec::EncodedDatabase db;
  try {
    db = codec::encode_database({{name, motion}}, settings);
  } catch (const std::exception&) {
    return;  // a motion the format cannot hold (reported by the job); nothing to decode
  }
  if (db.motions.empty()) return;
  const codec::EncodedMotion& m = db.motions[0];
  std::vector<double> reference;
  for (const codec::SimdTarget target : codec::available_simd_targets()) {
    const codec::ForcedSimdTarget forced(target);
    const std::vector<double> v = codec::decode_channels(settings, db.codebooks[m.codebook], m);
    if (reference.empty()) {
      reference = v;
      continue;
    }
    ASSERT_EQ(v.size(), reference.size()) << name;
    std::size_t first = v.size();
    for (std::size_t j = 0; j < v.size() && first == v.size(); ++j)
      if (!same_bits(v[j], reference[j])) first = j;
    EXPECT_EQ(first, v.size()) << name << " on " << codec::simd_target_name(target) << ": value " << first << " of "
                               << v.size() << " differs";
  }
  ++decoded;
}

}  // namespace

TEST(LaneDecoder, EverySimdTargetSolvesRandomSkeletonsToTheScalarBits) {
  int decoded = 0;
  const int tried = 60;
  test::for_each_random_motion(tried / 2, [&](const std::string& name, const Motion& motion) {
    expect_every_target_agrees(name, motion, decoded);
  });
  EXPECT_GE(decoded, tried * 9 / 10) << "most motions must encode, or the test checks little";
}

TEST(LaneDecoder, EverySimdTargetSolvesEveryExportersLayoutToTheScalarBits) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  int decoded = 0;
  const int tried = test::for_each_layout_motion([&](const std::string& name, const Motion& motion) {
    expect_every_target_agrees(name, motion, decoded);
  });
  EXPECT_EQ(decoded, tried);
}
