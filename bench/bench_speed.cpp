// Speed of the database job and of random access (issue 4's targets), on one folder:
// compress end to end (parse → archive) at N threads, peak resident memory, decode frames/s
// on one core, and the latency and bytes read to extract one motion (warm page cache, and
// cold when this process may drop the cache, i.e. runs as root; and from a reader kept open,
// whose codebook bases are then read once); given the mocapz binary, also
// the wall time of the whole `mocapz extract` command a user runs (process start included),
// with what the machine charged for starting a process and for a fresh page just before and
// after those commands (on a shared VM both change by the hour: docs/PIPELINE.md "OpenBLAS
// loaded at first use").
//   bench_speed [folder=../shared/data] [threads=2] [path/to/mocapz]
#include <spawn.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "cli/heap.hpp"
#include "codec/decoder.hpp"
#include "pipeline/database_job.hpp"

using namespace mocapz;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Bytes this process has read through read() so far (page cache or disk).
long long bytes_read() {
  std::ifstream io("/proc/self/io");
  std::string key;
  long long value = 0;
  while (io >> key >> value)
    if (key == "rchar:") return value;
  return -1;
}

bool drop_page_cache() {
  ::sync();
  std::ofstream drop("/proc/sys/vm/drop_caches");
  if (!drop) return false;
  drop << "3\n";
  return static_cast<bool>(drop);
}

// Runs `argv` (stdout and stderr inherited) and returns its wall time in ms, or -1 on failure.
double run_ms(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  auto t = Clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return since(t) * 1e3;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// What the machine charges a command apart from its own work, now: `/bin/true` spawned and
// waited for (ms, median of 30), and the first touch of a fresh 4 KiB page (µs, median of 5
// rounds of 1,000 pages). A command faults in a few hundred pages, so the second moves its time
// by milliseconds between phases of the same day.
struct MachineState {
  double spawn_ms = 0, page_us = 0;
};
MachineState machine_state() {
  MachineState m;
  std::vector<double> spawns, pages;
  for (int i = 0; i < 30; ++i) spawns.push_back(run_ms({"/bin/true"}));
  constexpr std::size_t kPages = 1000, kPage = 4096;
  for (int round = 0; round < 5; ++round) {
    void* p = mmap(nullptr, kPages * kPage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) break;
    madvise(p, kPages * kPage, MADV_NOHUGEPAGE);  // 4 KiB pages, as most of a command's
    auto* bytes = static_cast<volatile char*>(p);
    const auto t = Clock::now();
    for (std::size_t i = 0; i < kPages; ++i) bytes[i * kPage] = 1;
    pages.push_back(since(t) * 1e6 / kPages);
    munmap(p, kPages * kPage);
  }
  m.spawn_ms = median(spawns);
  m.page_us = median(pages);
  return m;
}
}  // namespace

int main(int argc, char** argv) {
  mocapz::cli::back_heap_with_huge_pages();  // the heap the mocapz command runs on (src/cli/heap.cpp)
  const std::string folder = argc > 1 ? argv[1] : "../shared/data";
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const std::string cli = argc > 3 ? argv[3] : "";
  const std::string path = (std::filesystem::temp_directory_path() / "bench_speed.mcz.h5").string();

  pipeline::JobResult result;
  double compress_s = 0;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    auto t = Clock::now();
    pipeline::JobOptions job;
    job.inputs = {folder};
    result = pipeline::run_database_job(job);
    archive::write_archive(path, result.contents);
    compress_s = since(t);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_mb = usage.ru_maxrss / 1024.0;
  const pipeline::StageTimes& st = result.times;

  // Decode on one core, from the encoded records in memory (no I/O).
  double decode_s = 0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const codec::EncodedDatabase& db = result.contents.database;
    auto t = Clock::now();
    for (const codec::EncodedMotion& m : db.motions) codec::decode_motion(db.settings, db.codebooks[m.codebook], m);
    decode_s = since(t);
  }

  // Extract: open the archive, decode one motion (what `mocapz extract` does, minus writing).
  const int motions = static_cast<int>(result.contents.database.motions.size());
  std::vector<double> warm_ms, bytes;
  // The motions at every tenth of the length distribution (shortest, …, median, …, longest),
  // so a median is the median motion's: a stride through the database order hit the same
  // long motion in every copy of a database made of copies.
  std::vector<int> by_length(static_cast<std::size_t>(motions));
  for (int i = 0; i < motions; ++i) by_length[i] = i;
  std::stable_sort(by_length.begin(), by_length.end(), [&](int a, int b) {
    return result.contents.database.motions[a].frame_count < result.contents.database.motions[b].frame_count;
  });
  std::vector<int> sample;
  for (int tenth = 0; tenth <= 10 && motions > 0; ++tenth) sample.push_back(by_length[(motions - 1) * tenth / 10]);
  for (int repeat = 0; repeat < 3; ++repeat)
    for (int i : sample) {
      const long long before = bytes_read();
      auto t = Clock::now();
      archive::ArchiveReader reader(path);
      const Motion m = reader.decode_motion(i);
      warm_ms.push_back(since(t) * 1e3);
      bytes.push_back(static_cast<double>(bytes_read() - before));
    }
  // From a reader already open (a long-lived process: a tool or game server pulling clips):
  // the bases of a codebook are read once, then only each motion's own rows.
  std::vector<double> open_ms;
  {
    archive::ArchiveReader reader(path);
    for (int i : sample) reader.decode_motion(i);  // every codebook the sample uses, loaded
    for (int repeat = 0; repeat < 3; ++repeat)
      for (int i : sample) {
        auto t = Clock::now();
        const Motion m = reader.decode_motion(i);
        open_ms.push_back(since(t) * 1e3);
      }
  }
  std::vector<double> cold_ms;
  bool cold = true;
  for (int i : sample) {
    if (!drop_page_cache()) {
      cold = false;
      break;
    }
    auto t = Clock::now();
    archive::ArchiveReader reader(path);
    reader.decode_motion(i);
    cold_ms.push_back(since(t) * 1e3);
  }
  // The command: `mocapz extract ARCHIVE --motion NAME -o motion.amc|bvh`, warm.
  std::vector<double> cli_ms;
  MachineState before, after;
  if (!cli.empty()) {
    before = machine_state();
    const std::string out_dir = (std::filesystem::temp_directory_path() / "bench_speed_extract").string();
    std::filesystem::create_directories(out_dir);
    for (int repeat = 0; repeat < 3; ++repeat)
      for (int i : sample) {
        const codec::EncodedMotion& m = result.contents.database.motions[i];
        const bool bvh = result.contents.motions[i].format == MotionFormat::Bvh;
        // Each command writes a new file, as a user extracting clips to their own names does
        // (untimed removal): written over the previous motion's file, the shortest motion,
        // sampled right after the longest, paid for truncating its 2.5 MB (14.8 ms against
        // 9.6 for a motion of 149 frames; docs/PIPELINE.md "The basis beside the stream").
        for (const char* name : {"/m.bvh", "/m.amc", "/m.asf"}) std::filesystem::remove(out_dir + name);
        const double ms = run_ms({cli, "extract", path, "--motion", m.name, "-o", out_dir + (bvh ? "/m.bvh" : "/m.amc")});
        if (ms < 0) {
          std::fprintf(stderr, "bench_speed: %s extract failed\n", cli.c_str());
          return 1;
        }
        cli_ms.push_back(ms);
      }
    std::filesystem::remove_all(out_dir);
    after = machine_state();
  }
  const double file = static_cast<double>(std::filesystem::file_size(path));
  std::printf("| input | motions | frames | input MB | threads | compress s | MB/s | frames/s | peak MB | decode frames/s (1 core) | extract warm ms (median) | from an open reader ms | extract cold ms (median) | `mocapz extract` command ms (median) | bytes read per extract | of archive |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::printf("| %s | %d | %lld | %.1f | %d | %.2f | %.1f | %.0f | %.0f | %.0f | %.2f | %.2f | %s | %s | %.0f | %.1f%% |\n", folder.c_str(), motions,
              result.frames, result.input_bytes / 1e6, threads, compress_s, result.input_bytes / 1e6 / compress_s,
              result.frames / compress_s, peak_mb, result.frames / decode_s, median(warm_ms), median(open_ms),
              cold ? (std::to_string(median(cold_ms)).substr(0, 5)).c_str() : "n/a (not root)",
              cli.empty() ? "n/a" : (std::to_string(median(cli_ms)).substr(0, 5)).c_str(), median(bytes),
              100.0 * median(bytes) / file);
  if (!cli_ms.empty()) {  // the command's median per sampled motion, shortest to longest
    std::printf("\n`mocapz extract` command ms by motion length:");
    for (std::size_t k = 0; k < sample.size(); ++k) {
      std::vector<double> runs;
      for (std::size_t r = k; r < cli_ms.size(); r += sample.size()) runs.push_back(cli_ms[r]);
      std::printf(" %s (%d frames) %.1f%s", result.contents.database.motions[sample[k]].name.c_str(),
                  result.contents.database.motions[sample[k]].frame_count, median(runs), k + 1 < sample.size() ? "," : "\n");
    }
    std::printf("\nThe machine around those commands (before | after): `/bin/true` spawned and waited for %.2f | %.2f ms, "
                "a fresh 4 KiB page %.1f | %.1f µs.\n",
                before.spawn_ms, after.spawn_ms, before.page_us, after.page_us);
  }
  std::printf("\ncompress stages (s): parse %.2f, clips %.2f, k-means %.2f, pca %.2f, components by bytes %.2f, "
              "encode+fix-ups+errors %.2f\n",
              st.parse, st.clips, st.kmeans, st.pca, st.component_choice, st.encode);
  std::remove(path.c_str());
  return 0;
}
