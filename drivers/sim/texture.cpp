// Procedural texture generation (value noise, specks, cracks) and mip pyramids.
#include "drivers/sim/texture.h"

#include <algorithm>
#include <cmath>

#include "drivers/sim/random.h"

namespace vcalib::sim {

MipTexture::MipTexture(const std::vector<float>& tile, int n) {
  std::vector<float> cur = tile;
  for (int size = n, l = 0; size >= 1; size /= 2, ++l) {
    Level L;
    L.n = size;
    L.mask = size - 1;
    L.scale = std::ldexp(1.0f, -l);
    L.offset = -0.5f + 0.5f * L.scale;
    const int stride = size + 1;
    L.texels.resize(static_cast<size_t>(stride) * stride);
    for (int y = 0; y <= size; ++y)
      for (int x = 0; x <= size; ++x) {
        const float v = cur[static_cast<size_t>((y % size) * size + (x % size))];
        L.texels[static_cast<size_t>(y * stride + x)] =
            static_cast<uint8_t>(std::clamp(std::lround(v), 0l, 255l));
      }
    levels_.push_back(std::move(L));
    if (size == 1) break;
    const int half = size / 2;
    std::vector<float> next(static_cast<size_t>(half) * half);
    for (int y = 0; y < half; ++y)
      for (int x = 0; x < half; ++x) {
        const size_t i0 = static_cast<size_t>(2 * y * size + 2 * x);
        next[static_cast<size_t>(y * half + x)] =
            0.25f * (cur[i0] + cur[i0 + 1] + cur[i0 + size] + cur[i0 + size + 1]);
      }
    cur.swap(next);
  }
}

std::vector<float> fractalNoise(int n, uint64_t seed,
                                const std::vector<std::pair<int, float>>& octaves) {
  std::vector<float> out(static_cast<size_t>(n) * n, 0.0f);
  uint64_t octave_index = 0;
  for (const auto& [cell, amplitude] : octaves) {
    const int g = n / cell;  // grid values per side
    Rng rng(streamSeed(seed, 100, octave_index++));
    std::vector<float> grid(static_cast<size_t>(g) * g);
    for (float& v : grid) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (int y = 0; y < n; ++y) {
      const int gy = y / cell;
      float fy = static_cast<float>(y % cell) / static_cast<float>(cell);
      fy = fy * fy * (3.0f - 2.0f * fy);
      const float* r0 = &grid[static_cast<size_t>(gy * g)];
      const float* r1 = &grid[static_cast<size_t>(((gy + 1) % g) * g)];
      for (int x = 0; x < n; ++x) {
        const int gx = x / cell, gx1 = (gx + 1) % g;
        float fx = static_cast<float>(x % cell) / static_cast<float>(cell);
        fx = fx * fx * (3.0f - 2.0f * fx);
        const float top = r0[gx] + fx * (r0[gx1] - r0[gx]);
        const float bot = r1[gx] + fx * (r1[gx1] - r1[gx]);
        out[static_cast<size_t>(y * n + x)] += amplitude * (top + fy * (bot - top));
      }
    }
  }
  return out;
}

namespace {

// Scales a zero-mean field to the given standard deviation around 128.
void normalize(std::vector<float>* v, float sigma) {
  double sum = 0, sum2 = 0;
  for (float x : *v) {
    sum += x;
    sum2 += static_cast<double>(x) * x;
  }
  const double mean = sum / static_cast<double>(v->size());
  const double sd = std::sqrt(std::max(1e-12, sum2 / static_cast<double>(v->size()) - mean * mean));
  for (float& x : *v) x = static_cast<float>(128.0 + (x - mean) * sigma / sd);
}

// Adds a soft disc of radius r (texels) and amplitude a at (cx, cy) on a wrapped tile.
void addSpeck(std::vector<float>* t, int n, double cx, double cy, double r, float a) {
  const int rr = static_cast<int>(std::ceil(r)) + 1;
  for (int dy = -rr; dy <= rr; ++dy)
    for (int dx = -rr; dx <= rr; ++dx) {
      const int x = static_cast<int>(std::floor(cx)) + dx,
                y = static_cast<int>(std::floor(cy)) + dy;
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      const double w = std::clamp(r + 0.5 - d, 0.0, 1.0);
      if (w <= 0) continue;
      (*t)[static_cast<size_t>(((y % n + n) % n) * n + ((x % n + n) % n))] +=
          a * static_cast<float>(w);
    }
}

}  // namespace

std::vector<float> asphaltTile(int n, uint64_t seed) {
  std::vector<float> t = fractalNoise(
      n, seed, {{1, 0.3f}, {2, 0.8f}, {4, 0.8f}, {8, 0.8f}, {16, 0.7f}, {32, 0.6f}, {64, 0.5f}});
  normalize(&t, 22.0f);
  Rng rng(streamSeed(seed, 200, 0));
  // Aggregate: light and dark stones of 1-3 texels radius.
  const int specks = n * n / 60;
  for (int i = 0; i < specks; ++i) {
    const double r = rng.uniform(0.6, 2.8);
    const float a =
        static_cast<float>(rng.uniform() < 0.55 ? rng.uniform(25, 60) : -rng.uniform(20, 50));
    addSpeck(&t, n, rng.uniform(0, n), rng.uniform(0, n), r, a);
  }
  // Cracks: dark random walks with slowly turning direction.
  const int cracks = std::max(4, n / 40);
  for (int c = 0; c < cracks; ++c) {
    double x = rng.uniform(0, n), y = rng.uniform(0, n), dir = rng.uniform(0, 2 * M_PI);
    const int steps = static_cast<int>(rng.uniform(80, 400));
    const double width = rng.uniform(0.5, 1.3);
    for (int s = 0; s < steps; ++s) {
      dir += rng.uniform(-0.35, 0.35);
      x += std::cos(dir);
      y += std::sin(dir);
      addSpeck(&t, n, x, y, width, -35.0f);
    }
  }
  for (float& v : t) v = std::clamp(v, 0.0f, 255.0f);
  return t;
}

std::vector<float> blotchTile(int n, uint64_t seed) {
  std::vector<float> t =
      fractalNoise(n, seed ^ 0xB10Cull, {{4, 0.5f}, {8, 1.0f}, {16, 1.0f}, {32, 0.8f}});
  normalize(&t, 40.0f);
  for (float& v : t) v = std::clamp(v, 0.0f, 255.0f);
  return t;
}

}  // namespace vcalib::sim
