// Temporary: ideal costs of fix-up coding schemes over an archive's fix-ups.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "archive/archive.hpp"
#include "codec/streams.hpp"

using namespace mocapz;

namespace {
int g_rate = 5;
int g_ctx = 0;
int g_q = 1;
constexpr int kM = 4;  // minimum effective frequency

struct Bin {
  std::uint16_t p = 1024;
  double cost(int b) const { return -std::log2((b ? 2048.0 - p : p) / 2048.0); }
  void update(int b) { p = b ? p - (p >> 5) : p + ((2048 - p) >> 5); }
};

struct Cdf {
  int n = 2;
  std::vector<int> c;  // n+1
  int count = 0;
  void init(int symbols, const std::vector<double>* counts) {
    n = symbols;
    c.assign(n + 1, 0);
    const int top = 32768 - n * kM;
    double total = 0;
    if (counts) for (double x : *counts) total += x + 0.02;
    double run = 0;
    for (int i = 0; i <= n; ++i) {
      c[i] = counts && total > 0 ? int(std::lround(top * run / total)) : top * i / n;
      if (i < n) run += counts ? (*counts)[i] + 0.02 : 1;
    }
    c[n] = top;
    if (g_q > 1) for (int i = 1; i < n; ++i) c[i] = std::max(c[i - 1], (c[i] + g_q / 2) / g_q * g_q);
  }
  double cost(int s) const { return -std::log2(double(c[s + 1] + (s + 1) * kM - c[s] - s * kM) / 32768.0); }
  void update(int s) {
    const int top = 32768 - n * kM;
    int rate = g_rate;
    if (g_rate < 0) rate = 4 + (count > 15) + (count > 31);
    ++count;
    for (int i = 1; i < n; ++i) c[i] += ((i > s ? top : 0) - c[i]) >> rate;
  }
};

// magnitude class of v != 0: symbol 0..15, extra bits
int value_symbol(int v, double& extra) {
  const int m = std::abs(v);
  int cls;
  if (m == 1) cls = 0, extra = 0;
  else if (m == 2) cls = 1, extra = 0;
  else if (m <= 4) cls = 2, extra = 1;
  else if (m <= 8) cls = 3, extra = 2;
  else if (m <= 16) cls = 4, extra = 3;
  else if (m <= 32) cls = 5, extra = 4;
  else if (m <= 64) cls = 6, extra = 5;
  else {
    cls = 7;
    const int r = m - 65;
    extra = 2 * std::floor(std::log2(r + 1)) + 1;
  }
  return 2 * cls + (v < 0 ? 1 : 0);
}

struct Event {
  int kind;  // 0 frame flag ctx, 1 bone sym, 2 value
  int ctx;
  int sym;
  double extra;
};

}  // namespace

int main(int argc, char** argv) {
  archive::ArchiveReader reader(argv[1]);
  if (argc > 2) g_rate = std::atoi(argv[2]);
  if (argc > 3) g_ctx = std::atoi(argv[3]);
  if (argc > 4) g_q = std::atoi(argv[4]);
  // per codebook: events per motion segment
  std::map<int, std::vector<std::vector<Event>>> segs;
  std::map<int, int> nsyms;
  double actual = 0;  // ctx -> symbols (per codebook shared namespace: ctx ids include cb)
  long long frames = 0, nvalues = 0, nzero = 0;
  for (int i = 0; i < reader.motion_count(); ++i) {
    codec::EncodedMotion m = reader.read_motion(i);
    frames += m.frame_count;
    actual += codec::fixup_stream_bytes(m, reader.codebook_of(i));
    const Skeleton& s = *m.skeleton;
    const int nb = int(s.bones.size());
    const std::vector<int> off = s.channel_offsets();
    std::vector<const codec::FixUp*> prev(nb, nullptr), cur(nb, nullptr);
    std::vector<int> prevclass(s.channel_count(), 0), curclass(s.channel_count(), 0);
    std::vector<int> prevsym(nb * 3, 0), cursym(nb * 3, 0);
    std::size_t next = 0;
    std::vector<Event>* seg = nullptr;
    int prev_any = 0;
    for (int f = 0; f < m.frame_count; ++f) {
      if (f % codec::kFixupSegmentFrames == 0) {
        segs[m.codebook].emplace_back();
        seg = &segs[m.codebook].back();
        std::fill(prev.begin(), prev.end(), nullptr);
        std::fill(prevclass.begin(), prevclass.end(), 0);
        std::fill(prevsym.begin(), prevsym.end(), 0);
        prev_any = 0;
      }
      std::fill(cur.begin(), cur.end(), nullptr);
      std::fill(curclass.begin(), curclass.end(), 0);
      std::fill(cursym.begin(), cursym.end(), 0);
      while (next < m.fixups.size() && m.fixups[next].frame == f) cur[m.fixups[next].bone] = &m.fixups[next], ++next;
      int any = 0;
      for (auto* p : cur) any |= p != nullptr;
      seg->push_back({0, prev_any, any, 0});
      if (any) {
        for (int k = 0; k < nb; ++k) {
          const int d = int(s.bones[k].dofs.size());
          if (d == 0) continue;
          const int had = prev[k] != nullptr;
          std::vector<int> v(d, 0);
          if (cur[k])
            for (int q = 0; q < d; ++q) v[q] = cur[k]->delta[q] - (had ? prev[k]->delta[q] : 0);
          for (int g = 0; g < d; g += 3) {
            const int gd = std::min(3, d - g);
            int mask = 0;
            for (int q = 0; q < gd; ++q) mask |= (v[g + q] != 0) << q;
            const int first = g == 0;
            int sym = first ? (cur[k] ? 1 + mask : 0) : mask;
            if (!first && !cur[k]) break;
            const int bc = (g_ctx & 2) ? prevsym[k * 3 + g / 3] : had;
            cursym[k * 3 + g / 3] = sym;
            const int nb_fixed = (g_ctx & 4) && k > 0 ? (cur[k - 1] != nullptr) : 0;
            const int ctx = ((k * 3 + g / 3) * 32 + bc * 2 + nb_fixed);
            nsyms[(m.codebook << 20) | (1 << 19) | ctx] = first ? 1 + (1 << gd) : (1 << gd);
            seg->push_back({1, ctx, sym, 0});
            if (!cur[k]) break;
          }
          if (!cur[k]) continue;
          for (int q = 0; q < d; ++q) {
            ++nvalues;
            const int ch = off[k] + q;
            if (v[q] == 0) {
              ++nzero;
              curclass[ch] = 0;
              continue;
            }
            double extra;
            const int sym = value_symbol(v[q], extra);
            int c2 = 0;
            if (g_ctx & 1) c2 = prevclass[ch];
            const int ctx = (ch * 2 + had) * 3 + c2;
            nsyms[(m.codebook << 20) | ctx] = 16;
            seg->push_back({2, ctx, sym, extra});
            curclass[ch] = std::abs(v[q]) <= 2 ? 1 : 2;
          }
        }
      }
      prev_any = any;
      std::swap(prev, cur);
      std::swap(prevclass, curclass);
      std::swap(prevsym, cursym);
    }
  }
  // priors: counts per codebook context
  double bits = 0, flagbits = 0, bonebits = 0, valbits = 0, extrabits = 0;
  long long symbols = 0;
  for (auto& [cb, list] : segs) {
    std::map<int, std::vector<double>> counts;
    std::map<int, std::array<double, 2>> fcounts;
    for (auto& sg : list)
      for (auto& e : sg) {
        if (e.kind == 0) { fcounts[e.ctx][e.sym] += 1; continue; }
        const int key = (cb << 20) | (e.kind == 1 ? 1 << 19 : 0) | e.ctx;
        auto& cv = counts[key];
        cv.resize(nsyms[key], 0);
        cv[e.sym] += 1;
      }
    for (auto& sg : list) {
      std::map<int, Cdf> models;
      Bin fl[2];
      for (int h = 0; h < 2; ++h) {
        const double z = fcounts[h][0], n = z + fcounts[h][1];
        if (n > 0) fl[h].p = 16 * std::clamp<int>(int((z * 128 + n / 2) / n), 1, 127);
      }
      for (auto& e : sg) {
        if (e.kind == 0) {
          const double c = fl[e.ctx].cost(e.sym);
          bits += c, flagbits += c;
          fl[e.ctx].update(e.sym);
          continue;
        }
        const int key = (cb << 20) | (e.kind == 1 ? 1 << 19 : 0) | e.ctx;
        auto it = models.find(key);
        if (it == models.end()) {
          it = models.emplace(key, Cdf{}).first;
          it->second.init(nsyms[key], &counts[key]);
        }
        const double c = it->second.cost(e.sym);
        it->second.update(e.sym);
        ++symbols;
        bits += c + e.extra;
        (e.kind == 1 ? bonebits : valbits) += c;
        extrabits += e.extra;
      }
    }
  }
  std::printf("actual fix-up bytes %.0f\n", actual);
  std::printf("frames %lld values %lld zero %.3f symbols/frame %.1f\n", frames, nvalues, double(nzero) / nvalues,
              double(symbols) / frames);
  std::printf("bytes %.0f (flags %.0f bones %.0f values %.0f extra %.0f)\n", bits / 8, flagbits / 8, bonebits / 8,
              valbits / 8, extrabits / 8);
}
