// mocap/side_threads.hpp: every part runs once, side parts off the caller's CPU, the first
// failing part's exception comes back; a motion's runs decoded on side threads (from a thread
// that has never run TBB work, as in a one-motion `extract`) are the serial decode's bits, and
// text written in parts is the one-thread text.
#include <gtest/gtest.h>
#include <sched.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <optional>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "archive/archive.hpp"
#include "archive/hdf5.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "mocap/amc.hpp"
#include "mocap/bvh.hpp"
#include "mocap/motion_io.hpp"
#include "mocap/side_threads.hpp"
#include "pipeline/database_job.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

int affinity_count() {
  cpu_set_t set;
  CPU_ZERO(&set);
  return sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : -1;
}

}  // namespace

TEST(SideThreads, EachPartRunsOnceAndSidePartsAvoidTheCallersCpu) {
  const int cpus = usable_cpus();
  ASSERT_GE(cpus, 1);
  EXPECT_EQ(cpus, affinity_count());
  for (int parts = 0; parts <= 5; ++parts) {
    std::atomic<int> runs[5] = {};
    std::atomic<int> mask[5] = {};
    std::thread::id ran_on[5];
    run_beside(parts, [&](int p) {
      runs[p]++;
      mask[p] = affinity_count();
      ran_on[p] = std::this_thread::get_id();
    });
    for (int p = 0; p < 5; ++p) EXPECT_EQ(runs[p].load(), p < parts ? 1 : 0) << parts << " parts, part " << p;
    if (parts >= 1) {
      EXPECT_EQ(ran_on[0], std::this_thread::get_id()) << "part 0 runs on the caller";
    }
    for (int p = 1; p < parts; ++p) {
      EXPECT_NE(ran_on[p], std::this_thread::get_id()) << parts << " parts, part " << p;
      EXPECT_EQ(mask[p].load(), cpus > 1 ? cpus - 1 : 1) << "a side part may run on every CPU but the caller's";
    }
  }
  EXPECT_EQ(affinity_count(), cpus) << "the caller's own CPUs are left as they were";
}

TEST(SideThreads, TheFirstFailingPartsExceptionComesBackAfterAllRan) {
  for (const int first_failing : {0, 1, 2}) {
    std::atomic<int> ran{0};
    try {
      run_beside(4, [&](int p) {
        ++ran;
        if (p >= first_failing && p != 3) throw std::runtime_error("part " + std::to_string(p));
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "part " + std::to_string(first_failing));
    }
    EXPECT_EQ(ran.load(), 4);
  }
}

TEST(SideThreads, RunsDecodedBesideAreTheSerialDecodeBitForBit) {
  // A CMU BVH of 6 runs and a CMU ASF/AMC motion of 63: whole, and windows of 4 and more runs
  // (cut into parts) — decoded from a thread that never ran TBB work (side threads), with one
  // thread allowed (serial) and inside a TBB arena (its tasks).
  MOCAPZ_REQUIRE_SHARED_DATA();
  std::vector<NamedMotion> motions;
  SkeletonCache cache;
  for (const char* file : {"/cmu-bvh/02/02_01.bvh", "/cmu/135/135_06.amc"}) {
    const Discovery d = discover_motions({test::shared_data_dir() + file});
    ASSERT_EQ(d.sources.size(), 1u);
    motions.push_back({d.sources[0].name, load_motion(d.sources[0], {}, cache)});
  }
  CodecSettings settings;
  settings.components_by_bytes = 0;  // clips with coefficients: their frames solved, not reused
  const EncodedDatabase db = encode_database(motions, settings);
  for (const EncodedMotion& m : db.motions) {
    const Codebook& cb = db.codebooks[m.codebook];
    ASSERT_GE(m.frame_count, 5 * kDecodeRunFrames) << m.name;
    for (const FrameWindow w : {FrameWindow{0, m.frame_count}, FrameWindow{kDecodeRunFrames + 5, 4 * kDecodeRunFrames},
                                FrameWindow{3, m.frame_count - 40}}) {
      std::vector<double> serial, beside, tasks;
      {
        const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        serial = decode_motion(settings, cb, m, w).values;
      }
      std::thread fresh([&] {
        ASSERT_EQ(tbb::this_task_arena::current_thread_index(), int{tbb::task_arena::not_initialized});
        beside = decode_motion(settings, cb, m, w).values;
      });
      fresh.join();
      tbb::task_arena(2).execute([&] { tasks = decode_motion(settings, cb, m, w).values; });
      ASSERT_EQ(serial.size(), std::size_t(w.count) * m.skeleton->channel_count()) << m.name;
      ASSERT_EQ(beside.size(), serial.size());
      ASSERT_EQ(tasks.size(), serial.size());
      EXPECT_EQ(0, std::memcmp(beside.data(), serial.data(), serial.size() * sizeof(double))) << m.name << " " << w.first;
      EXPECT_EQ(0, std::memcmp(tasks.data(), serial.data(), serial.size() * sizeof(double))) << m.name << " " << w.first;
    }
  }
}

TEST(SideThreads, TextWrittenInPartsIsTheOneThreadText) {
  // The writers' frames cut into 2–5 parts on side threads (mocap/side_threads.hpp
  // append_in_parts) give the one-thread text byte for byte: an ASF/AMC motion (its own
  // line order), a CMU BVH, and counts that leave parts of one frame and parts of none.
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  for (const char* file : {"/cmu/07/07_01.amc", "/cmu-bvh/02/02_01.bvh"}) {
    const Discovery d = discover_motions({test::shared_data_dir() + file});
    ASSERT_EQ(d.sources.size(), 1u);
    const Motion motion = load_motion(d.sources[0], {}, cache);
    const bool amc = motion.skeleton->format == SkeletonFormat::Asf;
    const auto write = [&](const Motion& m, int threads) { return amc ? write_amc(m, threads) : write_bvh(m, threads); };
    const std::string one = write(motion, 1);
    for (int threads = 2; threads <= 5; ++threads) EXPECT_EQ(write(motion, threads), one) << file << " on " << threads;
    for (const int frames : {1, 2, 3}) {  // fewer frames than parts: one part
      Motion few = motion;
      few.frame_count = frames;
      few.values.resize(std::size_t(frames) * motion.channel_count());
      EXPECT_EQ(write(few, 4), write(few, 1)) << file << ", " << frames << " frames";
    }
  }
  std::string out = "head ";
  append_in_parts(out, 7, 3, [](std::string& text, int from, int to) {
    for (int i = from; i < to; ++i) text += std::to_string(i);
  });
  EXPECT_EQ(out, "head 0123456");
}

TEST(SideThreads, ALoneClustersBasisReadBesideTheStreamDecodesTheSame) {
  // A codebook of one cluster with components (K = 1): a fresh reader's first motion, read
  // from a thread that never ran TBB work, decodes its basis on a side thread while the
  // stream and the fix-ups (as terms) are read (archive_reader.cpp). The numbers are a
  // one-thread reader's, whole and in windows; a damaged basis is the same ArchiveError either
  // way, and a damaged stream is still reported first.
  MOCAPZ_REQUIRE_SHARED_DATA();
  pipeline::JobOptions job;
  job.inputs = {test::shared_data_dir() + "/cmu-bvh/02"};
  job.codec.components_by_bytes = 0;
  const pipeline::JobResult result = pipeline::run_database_job(job);
  ASSERT_EQ(result.contents.database.codebooks.size(), 1u);
  ASSERT_EQ(result.contents.database.codebooks[0].clusters.size(), 1u);
  const codec::Codebook& cb = result.contents.database.codebooks[0];
  ASSERT_GE(cb.clusters[0].components * cb.dimension(), 100'000) << "enough basis to be read beside";
  const std::string path = (std::filesystem::temp_directory_path() / ("side_basis_" + std::to_string(::getpid()) + ".mcz.h5")).string();
  archive::write_archive(path, result.contents);
  const auto decode_first = [&](const std::string& file, bool one_thread, codec::FrameWindow window = {0, 0}) {
    std::vector<double> values;
    std::string error;
    std::thread fresh([&] {
      std::optional<tbb::global_control> one;
      if (one_thread) one.emplace(tbb::global_control::max_allowed_parallelism, 1);
      try {
        archive::ArchiveReader reader(file);
        values = (window.count > 0 ? reader.decode_motion(0, window) : reader.decode_motion(0)).values;
      } catch (const archive::ArchiveError& e) {
        error = e.what();
      }
    });
    fresh.join();
    return std::pair{values, error};
  };
  const auto [serial, serial_error] = decode_first(path, true);
  const auto [beside, beside_error] = decode_first(path, false);
  ASSERT_EQ(serial_error, "");
  ASSERT_EQ(beside_error, "");
  ASSERT_FALSE(serial.empty());
  ASSERT_EQ(beside.size(), serial.size());
  EXPECT_EQ(0, std::memcmp(beside.data(), serial.data(), serial.size() * sizeof(double)));
  for (const codec::FrameWindow w : {codec::FrameWindow{30, 300}, codec::FrameWindow{0, 256}}) {  // windows beside too
    const auto [one, one_error] = decode_first(path, true, w);
    const auto [two, two_error] = decode_first(path, false, w);
    ASSERT_EQ(one.size(), std::size_t(w.count) * serial.size() / result.contents.database.motions[0].frame_count);
    ASSERT_EQ(two.size(), one.size());
    EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(double))) << w.first;
  }
  // Damage: the basis's first bytes (a code table no stream has), then also the motion's stream.
  const std::string damaged = path + ".damaged.h5";
  for (const bool stream_too : {false, true}) {
    std::filesystem::copy_file(path, damaged, std::filesystem::copy_options::overwrite_existing);
    {
      archive::Handle f(H5Fopen(damaged.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
      ASSERT_TRUE(f);
      const auto overwrite = [&](const char* name, std::size_t count) {
        std::vector<std::uint8_t> bytes = archive::read_vector<std::uint8_t>(f.get(), name);
        ASSERT_GT(bytes.size(), count);
        for (std::size_t k = 0; k < count; ++k) bytes[k] = 0xff;
        H5Ldelete(f.get(), name, H5P_DEFAULT);
        const std::string n = name;
        archive::Handle g(H5Gopen2(f.get(), n.substr(0, n.rfind('/')).c_str(), H5P_DEFAULT));
        archive::write_vector<std::uint8_t>(g.get(), n.substr(n.rfind('/') + 1), bytes);
      };
      overwrite("codebooks/0/basis_stream", 64);
      if (stream_too) overwrite("motions/stream", 16);
    }
    const auto [a, serial_damage] = decode_first(damaged, true);
    const auto [b, beside_damage] = decode_first(damaged, false);
    EXPECT_NE(serial_damage, "") << "damage not found";
    EXPECT_EQ(beside_damage, serial_damage);
    EXPECT_EQ(serial_damage.find(stream_too ? "motion " : "basis_stream") != std::string::npos, true) << serial_damage;
  }
  std::filesystem::remove(damaged);
  std::filesystem::remove(path);
}
