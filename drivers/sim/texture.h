// Seeded procedural textures for the simulator: tiled, mip-mapped 8-bit tiles with fast sampling.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace vcalib::sim {

/// A square power-of-two tile with a full mip pyramid; sampling wraps around (tiled plane).
class MipTexture {
 public:
  MipTexture() = default;
  /// Builds the pyramid from an n x n level-0 tile (n a power of two, row-major, grey 0..255).
  MipTexture(const std::vector<float>& tile, int n);

  int size() const { return levels_.empty() ? 0 : levels_[0].n; }
  /// Trilinear sample at level-0 texel coordinates (u fast axis, v slow axis); `level` is the
  /// mip level (log2 of the footprint in level-0 texels, clamped to the pyramid).
  __attribute__((always_inline)) float sample(float u, float v, float level) const {
    if (!(level > 0.0f)) return bilinear(levels_[0], u, v);
    const int top = static_cast<int>(levels_.size()) - 1;
    if (level >= static_cast<float>(top)) return levels_[top].texels[0];
    const int l = static_cast<int>(level);
    const float f = level - static_cast<float>(l);
    const float a = bilinearAt(l, u, v);
    const float b = bilinearAt(l + 1, u, v);
    return a + f * (b - a);
  }

 private:
  struct Level {
    int n = 0;                          // texels per side
    int mask = 0;                       // n - 1
    float scale = 1.0f, offset = 0.0f;  // level-0 texel coordinates -> this level's
    std::vector<uint8_t> texels;        // (n + 1) x (n + 1), last row/column wrapped copies
  };
  static int floorInt(float x) {
    const int i = static_cast<int>(x);
    return i - (static_cast<float>(i) > x);
  }
  static float bilinear(const Level& L, float u, float v) {
    const int iu = floorInt(u), iv = floorInt(v);
    const float au = u - static_cast<float>(iu), av = v - static_cast<float>(iv);
    const int stride = L.n + 1;
    const uint8_t* p = &L.texels[static_cast<size_t>((iv & L.mask) * stride + (iu & L.mask))];
    const float t0 = p[0], t1 = p[1], b0 = p[stride], b1 = p[stride + 1];
    const float top = t0 + au * (t1 - t0);
    const float bot = b0 + au * (b1 - b0);
    return top + av * (bot - top);
  }
  float bilinearAt(int l, float u, float v) const {
    const Level& L = levels_[static_cast<size_t>(l)];
    return bilinear(L, u * L.scale + L.offset, v * L.scale + L.offset);
  }

  std::vector<Level> levels_;
};

/// Sum of value-noise octaves on an n x n wrapped tile: octaves are (cell size in texels,
/// amplitude) pairs; cell sizes must divide n. Zero-mean, smooth (cubic) interpolation.
std::vector<float> fractalNoise(int n, uint64_t seed,
                                const std::vector<std::pair<int, float>>& octaves);

/// Asphalt tile: multi-scale grain, aggregate specks and dark cracks, mean 128.
std::vector<float> asphaltTile(int n, uint64_t seed);
/// Low-frequency blotches (patches, stains), mean 128.
std::vector<float> blotchTile(int n, uint64_t seed);

}  // namespace vcalib::sim
