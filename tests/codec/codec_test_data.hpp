// Test data for the codec core: synthetic generators and real clip vectors built from the
// shared CMU AMC files with a deliberately minimal parser (the codec tests must not depend
// on src/mocap). A "clip vector" here is `clip_frames` consecutive frames of every AMC value
// concatenated — not the real Bezier/marker vectors, but real, correlated, mixed-scale data.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#ifndef MOCAPZ_SHARED_DATA
#define MOCAPZ_SHARED_DATA "../shared/data"
#endif

namespace mocapz::codec::test {

inline std::filesystem::path shared_cmu() { return std::filesystem::path(MOCAPZ_SHARED_DATA) / "cmu"; }

// The AMC files of `subject` whose name starts with `prefix` (e.g. "07", "07_0"), sorted.
inline std::vector<std::filesystem::path> amc_files(const std::string& subject, const std::string& prefix) {
  std::vector<std::filesystem::path> files;
  const auto dir = shared_cmu() / subject;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".amc" && name.rfind(prefix, 0) == 0) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Every frame of an AMC file as its values in file order (bone names dropped). Accepts CRLF.
inline std::vector<std::vector<float>> read_amc_frames(const std::filesystem::path& path) {
  std::vector<std::vector<float>> frames;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#' || line[0] == ':') continue;
    if (line.find_first_not_of("0123456789 \t") == std::string::npos) {
      frames.emplace_back();  // a frame number
      continue;
    }
    if (frames.empty()) continue;
    std::istringstream fields(line);
    std::string bone;
    fields >> bone;
    double v;
    while (fields >> v) frames.back().push_back(static_cast<float>(v));
  }
  return frames;
}

struct VectorSet {
  std::vector<float> data;  // rows × dim, row-major
  std::size_t rows = 0;
  int dim = 0;
};

// Windows of `clip_frames` consecutive frames, starting every `stride` frames, of each file.
// Files whose frames have a different value count than the first file's are skipped.
inline VectorSet clip_vectors(const std::vector<std::filesystem::path>& files, int clip_frames, int stride) {
  VectorSet set;
  std::size_t per_frame = 0;
  for (const auto& file : files) {
    const auto frames = read_amc_frames(file);
    if (frames.empty()) continue;
    if (per_frame == 0) per_frame = frames[0].size();
    bool consistent = per_frame > 0;
    for (const auto& f : frames) consistent = consistent && f.size() == per_frame;
    if (!consistent) continue;
    for (std::size_t start = 0; start + clip_frames <= frames.size(); start += stride) {
      for (int t = 0; t < clip_frames; ++t)
        set.data.insert(set.data.end(), frames[start + t].begin(), frames[start + t].end());
      ++set.rows;
    }
  }
  set.dim = static_cast<int>(per_frame * clip_frames);
  return set;
}

// Standard normal deviates from a fixed generator (test data only; platform differences in
// std::normal_distribution do not matter to these tests' assertions).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()() { return normal_(engine_); }

 private:
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_;
};

// `per_blob` points around each of `centres` (blobs × dim, row-major) with noise `sigma`,
// interleaved (point i belongs to blob i % blobs). Labels to `label`.
inline std::vector<float> blobs(const std::vector<double>& centres, int blobs, int dim, int per_blob,
                                double sigma, std::uint64_t seed, std::vector<int>* label) {
  Gaussian g(seed);
  std::vector<float> data;
  data.reserve(static_cast<std::size_t>(blobs) * per_blob * dim);
  for (int i = 0; i < blobs * per_blob; ++i) {
    const int b = i % blobs;
    if (label != nullptr) label->push_back(b);
    for (int j = 0; j < dim; ++j) data.push_back(static_cast<float>(centres[b * dim + j] + sigma * g()));
  }
  return data;
}

}  // namespace mocapz::codec::test
