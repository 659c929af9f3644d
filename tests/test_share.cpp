// An encode shared by processes (codec/share.hpp), with threads standing in for an MPI job's
// processes: every build runs it (the MPI build's own test, tests/mpi_test.sh, uses mpirun).
#include <gtest/gtest.h>
#include <unistd.h>

#include <barrier>
#include <filesystem>
#include <thread>

#include "archive/archive.hpp"
#include "codec/share.hpp"
#include "mocap/text_reader.hpp"
#include "pipeline/database_job.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace mocapz;

namespace {

// What the processes exchange, and a barrier for each collective step.
struct Exchange {
  explicit Exchange(int n) : barrier(n), values(n), bytes(n) {}
  std::barrier<> barrier;
  std::vector<std::vector<std::uint64_t>> values;
  std::vector<std::vector<std::uint8_t>> bytes;
};

class ThreadShare final : public codec::EncodeShare {
 public:
  ThreadShare(int process, Exchange& exchange)
      : EncodeShare(process, static_cast<int>(exchange.values.size())), exchange_(exchange) {}
  void sum(std::vector<std::uint64_t>& values) override {
    reduce(values, [](std::uint64_t a, std::uint64_t b) { return a + b; });
  }
  void max(std::vector<std::uint64_t>& values) override {
    reduce(values, [](std::uint64_t a, std::uint64_t b) { return std::max(a, b); });
  }
  std::vector<std::vector<std::uint8_t>> gather_to_writer(std::vector<std::uint8_t>&& mine) override {
    exchange_.bytes[process()] = std::move(mine);
    exchange_.barrier.arrive_and_wait();
    std::vector<std::vector<std::uint8_t>> all;
    if (writes()) {
      all = std::move(exchange_.bytes);
      exchange_.bytes.resize(all.size());  // for the next step
    }
    exchange_.barrier.arrive_and_wait();
    return all;
  }
  void broadcast(std::vector<std::uint8_t>& bytes, int from) override {
    if (process() == from) exchange_.bytes[from] = bytes;
    exchange_.barrier.arrive_and_wait();
    if (process() != from) bytes = exchange_.bytes[from];
    exchange_.barrier.arrive_and_wait();
  }

 private:
  template <typename Op>
  void reduce(std::vector<std::uint64_t>& values, Op op) {
    exchange_.values[process()] = values;
    exchange_.barrier.arrive_and_wait();
    for (int p = 0; p < processes(); ++p)
      if (p != process())
        for (std::size_t i = 0; i < values.size(); ++i) values[i] = op(values[i], exchange_.values[p].at(i));
    exchange_.barrier.arrive_and_wait();
  }
  Exchange& exchange_;
};

std::string archive_bytes(const pipeline::JobResult& result, const std::string& tag) {
  const std::string path = (fs::temp_directory_path() / ("test_share_" + tag + std::to_string(::getpid()) + ".mcz.h5")).string();
  archive::write_archive(path, result.contents);
  std::string bytes = read_file(path);
  std::remove(path.c_str());
  return bytes;
}

pipeline::JobOptions small_database() {
  pipeline::JobOptions job;
  // Under the sanitizers, two files of the BVH folder (test_support.hpp kDataStride: they
  // check code paths, and the three-process test took 60 s of the sanitizer run).
  const std::string bvh = test::shared_data_dir() + "/cmu-bvh/02";
  job.inputs = {test::shared_data_dir() + "/cmu/07", std::string(MOCAPZ_FIXTURES) + "/bvh/tiny.bvh",
                std::string(MOCAPZ_FIXTURES) + "/bvh/unusual.bvh", std::string(MOCAPZ_FIXTURES) + "/bvh/stretching_abdomen.bvh",
                std::string(MOCAPZ_FIXTURES) + "/asf_amc/mini.amc"};
  if (test::kDataStride > 1) {
    job.inputs.push_back(bvh + "/02_01.bvh");
    job.inputs.push_back(bvh + "/02_02.bvh");
  } else {
    job.inputs.push_back(bvh);
  }
  job.codec.clusters = 3;
  return job;
}

}  // namespace

TEST(EncodeShare, SplitByWeightIsContiguousAndBalanced) {
  EXPECT_EQ(codec::split_by_weight({100, 100, 100, 100}, 2), (std::vector<int>{0, 0, 1, 1}));
  EXPECT_EQ(codec::split_by_weight({100, 100, 100, 100}, 1), (std::vector<int>{0, 0, 0, 0}));
  // A long motion is never split: it goes where its middle falls.
  EXPECT_EQ(codec::split_by_weight({10, 1000, 10, 10}, 2), (std::vector<int>{0, 0, 1, 1}));
  EXPECT_EQ(codec::split_by_weight({10, 10, 1000, 10}, 2), (std::vector<int>{0, 0, 1, 1}));
  // More processes than motions: some encode nothing.
  EXPECT_EQ(codec::split_by_weight({5, 5}, 4), (std::vector<int>{1, 3}));
  EXPECT_EQ(codec::split_by_weight({0, 0}, 3), (std::vector<int>{0, 0}));
  const std::vector<int> owner = codec::split_by_weight({7, 300, 12, 45, 900, 3, 3, 120, 64}, 3);
  EXPECT_TRUE(std::is_sorted(owner.begin(), owner.end()));
  EXPECT_EQ(owner.back(), 2);
}

TEST(EncodeShare, EachTopologyIsSplitOnItsOwn) {
  // Topologies are encoded one after the other: each is split between the processes, or one
  // process would idle through another's topology.
  Exchange exchange(2);
  ThreadShare second(1, exchange);
  second.split({100, 100, 100, 100, 50}, {0, 0, 1, 1, 1});
  EXPECT_EQ((std::vector<bool>{second.owns(0), second.owns(1), second.owns(2), second.owns(3), second.owns(4)}),
            (std::vector<bool>{false, true, false, true, true}));
}

TEST(EncodeShare, ThreeProcessesWriteTheOneProcessArchive) {
  // Two topologies from the shared data, three from fixtures, one input that fails; bounded
  // too (the writer moves the motions it receives to its scratch file).
  MOCAPZ_REQUIRE_SHARED_DATA();
  for (std::size_t memory_mb : {std::size_t(0), std::size_t(64)}) {
    pipeline::JobOptions serial = small_database();
    serial.memory_mb = memory_mb;
    const pipeline::JobResult one = pipeline::run_database_job(serial);
    ASSERT_EQ(one.failures.size(), 1u);  // unusual.bvh
    const std::string expected = archive_bytes(one, "one");

    constexpr int kProcesses = 3;
    Exchange exchange(kProcesses);
    std::vector<pipeline::JobResult> results(kProcesses);
    std::vector<std::thread> processes;
    for (int p = 0; p < kProcesses; ++p)
      processes.emplace_back([&, p] {
        ThreadShare share(p, exchange);
        pipeline::JobOptions job = small_database();
        job.memory_mb = memory_mb;
        job.share = &share;
        results[p] = pipeline::run_database_job(job);
      });
    for (std::thread& t : processes) t.join();
    EXPECT_TRUE(results[0].writes);
    EXPECT_FALSE(results[1].writes);
    EXPECT_TRUE(results[2].contents.database.motions.empty());
    EXPECT_EQ(results[1].failures.size(), 1u);  // every process knows every input
    EXPECT_TRUE(archive_bytes(results[0], "three") == expected) << "memory_mb " << memory_mb;
  }
}

TEST(EncodeShare, PackedMotionsComeBackWhole) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  pipeline::JobOptions job;
  job.inputs = {test::shared_data_dir() + "/cmu/07/07_01.amc"};
  const pipeline::JobResult result = pipeline::run_database_job(job);
  const codec::EncodedMotion& m = result.contents.database.motions.at(0);
  codec::EncodeReport report;
  report.motion_error = {result.contents.motions.at(0).error};
  report.total_error.add_error(0.25, 3, 4);
  report.fixup_count = 17;
  std::vector<std::uint8_t> bytes;
  codec::pack_encoded(0, m, report, bytes);
  codec::EncodedDatabase db = result.contents.database;
  db.motions[0].coefficients.clear();
  db.motions[0].packed_fixups.clear();
  std::vector<codec::EncodeReport> reports(1);
  const std::uint8_t* in = bytes.data();
  EXPECT_EQ(codec::unpack_encoded(in, bytes.data() + bytes.size(), db, reports), 0u);
  EXPECT_EQ(in, bytes.data() + bytes.size());
  EXPECT_EQ(db.motions[0].coefficients, m.coefficients);
  EXPECT_EQ(db.motions[0].cluster, m.cluster);
  EXPECT_EQ(db.motions[0].packed_fixups, m.packed_fixups);
  EXPECT_EQ(db.motions[0].packed_fixup_count, m.packed_fixup_count);
  EXPECT_EQ(reports[0].fixup_count, 17);
  EXPECT_EQ(reports[0].total_error.stats().max_cm, 0.25);
  EXPECT_EQ(reports[0].total_error.stats().worst_frame, 3);
  // A short buffer is a bug, caught.
  in = bytes.data();
  EXPECT_THROW(codec::unpack_encoded(in, bytes.data() + bytes.size() - 1, db, reports), ContractViolation);
}
