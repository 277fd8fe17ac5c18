// HDR environments on the CPU (see environment.h): the sun, the irradiance cube, the
// GGX-prefiltered cube and the DFG table.
#include "environment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <thread>

#include "low_discrepancy.h"

namespace sss {
namespace {
// The direction through the centre of texel (x, y) of a cube face `size` texels wide.
glm::vec3 texelCentreDirection(uint32_t face, float x, float y, uint32_t size) {
  return cubeDirection(face, 2.0f * (x + 0.5f) / float(size) - 1.0f, 2.0f * (y + 0.5f) / float(size) - 1.0f);
}

constexpr double kPi = std::numbers::pi;
constexpr glm::vec3 kLuma{0.2126f, 0.7152f, 0.0722f};

// The sun: the region around the map's brightest pixel of pixels above kSunThreshold of its
// luminance, taken when it is at most kSunMaxRadius across (a compact light, not a bright sky)
// and its peak at least kSunContrast times the map's median luminance (bright against the
// rest). On the shared maps (docs/environment.md): the sunset's sun (4 pixels, 0.4 degrees, a
// peak 7000 times the median), the studio's main soft box (2.8 degrees, 62 % of the map's
// power); the city square's brightest patch grows to 57 degrees at that threshold: no sun.
constexpr float kSunThreshold = 0.1f;
constexpr double kSunMaxRadius = 5.0 * kPi / 180.0;
constexpr float kSunContrast = 100.0f;

float luminance(glm::vec3 c) { return glm::dot(c, kLuma); }

// A map with its luminance and each pixel's solid angle.
struct Measured {
  const EnvironmentImage& map;
  std::vector<float> lum;
  std::vector<double> rowSolidAngle;
  explicit Measured(const EnvironmentImage& m) : map(m), lum(size_t(m.width) * m.height), rowSolidAngle(m.height) {
    for (uint32_t y = 0; y < m.height; ++y) {
      rowSolidAngle[y] = equirectPixelSolidAngle(y, m.width, m.height);
      for (uint32_t x = 0; x < m.width; ++x) lum[size_t(y) * m.width + x] = luminance(m.at(x, y));
    }
  }
  double power() const {
    double total = 0.0;
    for (uint32_t y = 0; y < map.height; ++y)
      for (uint32_t x = 0; x < map.width; ++x) total += lum[size_t(y) * map.width + x] * rowSolidAngle[y];
    return total;
  }
};

// The 8-connected region of pixels brighter than `threshold` around `seed` (wrapping in x).
std::vector<uint32_t> brightRegion(const Measured& m, uint32_t seed, float threshold) {
  const uint32_t w = m.map.width, h = m.map.height;
  std::vector<char> seen(size_t(w) * h, 0);
  std::vector<uint32_t> region;
  std::queue<uint32_t> todo;
  todo.push(seed);
  seen[seed] = 1;
  while (!todo.empty()) {
    const uint32_t i = todo.front();
    todo.pop();
    region.push_back(i);
    const int x = int(i % w), y = int(i / w);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int yy = y + dy;
        if (yy < 0 || yy >= int(h)) continue;
        const uint32_t j = uint32_t(yy) * w + uint32_t((x + dx + int(w)) % int(w));
        if (!seen[j] && m.lum[j] > threshold) {
          seen[j] = 1;
          todo.push(j);
        }
      }
  }
  return region;
}

// The mean colour of the pixels that touch `region` from outside: what the sky around the sun
// looks like, which fills its place.
glm::vec3 surroundingColour(const EnvironmentImage& map, const std::vector<uint32_t>& region) {
  const uint32_t w = map.width, h = map.height;
  std::vector<char> inside(size_t(w) * h, 0);
  for (uint32_t i : region) inside[i] = 1;
  glm::dvec3 sum(0.0);
  size_t count = 0;
  std::vector<char> counted(size_t(w) * h, 0);
  for (uint32_t i : region) {
    const int x = int(i % w), y = int(i / w);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int yy = y + dy;
        if (yy < 0 || yy >= int(h)) continue;
        const uint32_t j = uint32_t(yy) * w + uint32_t((x + dx + int(w)) % int(w));
        if (inside[j] || counted[j]) continue;
        counted[j] = 1;
        sum += glm::dvec3(map.at(j % w, j / w));
        ++count;
      }
  }
  return count ? glm::vec3(sum / double(count)) : glm::vec3(0.0f);
}

// atan2 within 1e-5 radians (a degree-11 odd polynomial on [0, 1], then the octant): the
// prefilter's millions of lookups spent a fifth of their time in libm's atan2 and asin.
float fastAtan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float lo = std::min(ax, ay), hi = std::max(ax, ay);
  const float a = hi > 0.0f ? lo / hi : 0.0f, s = a * a;
  float r = ((((-0.0117212f * s + 0.05265332f) * s - 0.11643287f) * s + 0.19354346f) * s - 0.33262347f) * s + 0.99997726f;
  r *= a;
  if (ay > ax) r = 1.57079637f - r;
  if (x < 0.0f) r = 3.14159274f - r;
  return y < 0.0f ? -r : r;
}

// equirectUv for a unit direction, with fastAtan2 (asin(y) = atan2(y, sqrt(1 - y^2))).
glm::vec2 fastEquirectUv(glm::vec3 d) {
  const float y = std::clamp(d.y, -1.0f, 1.0f);
  return {fastAtan2(d.z, d.x) * float(0.5 / kPi) + 0.5f,
          0.5f - fastAtan2(y, std::sqrt(std::max(0.0f, 1.0f - y * y))) * float(1.0 / kPi)};
}

// A map and its box-filtered mip pyramid, sampled bilinearly (wrapping in x, clamped in y).
class EquirectPyramid {
 public:
  explicit EquirectPyramid(const EnvironmentImage& map) {
    levels_.push_back(map);
    while (levels_.back().width > 8 && levels_.back().height > 4) {
      const EnvironmentImage& src = levels_.back();
      EnvironmentImage dst{src.width / 2, src.height / 2, {}};
      dst.rgb.resize(size_t(dst.width) * dst.height * 3);
      for (uint32_t y = 0; y < dst.height; ++y)
        for (uint32_t x = 0; x < dst.width; ++x) {
          const glm::vec3 c = 0.25f * (src.at(2 * x, 2 * y) + src.at(2 * x + 1, 2 * y) + src.at(2 * x, 2 * y + 1) +
                                       src.at(2 * x + 1, 2 * y + 1));
          float* p = &dst.rgb[(size_t(y) * dst.width + x) * 3];
          p[0] = c.r, p[1] = c.g, p[2] = c.b;
        }
      levels_.push_back(std::move(dst));
    }
  }
  size_t levels() const { return levels_.size(); }
  const EnvironmentImage& level(size_t i) const { return levels_[i]; }
  // The radiance towards `d`, from level `lod` (fractional: between two levels).
  glm::vec3 sample(glm::vec3 d, float lod) const {
    lod = std::clamp(lod, 0.0f, float(levels_.size() - 1));
    const size_t l0 = size_t(lod);
    const size_t l1 = std::min(l0 + 1, levels_.size() - 1);
    const float f = lod - float(l0);
    const glm::vec2 uv = fastEquirectUv(d);
    const glm::vec3 a = bilinear(levels_[l0], uv);
    return f > 0.0f ? glm::mix(a, bilinear(levels_[l1], uv), f) : a;
  }

 private:
  static glm::vec3 bilinear(const EnvironmentImage& m, glm::vec2 uv) {
    const float fx = uv.x * float(m.width) - 0.5f, fy = uv.y * float(m.height) - 0.5f;
    const float x0f = std::floor(fx), y0f = std::floor(fy);
    const float tx = fx - x0f, ty = fy - y0f;
    const int x0 = int(x0f), y0 = int(y0f);
    auto at = [&](int x, int y) {
      x = ((x % int(m.width)) + int(m.width)) % int(m.width);
      y = std::clamp(y, 0, int(m.height) - 1);
      return m.at(uint32_t(x), uint32_t(y));
    };
    return glm::mix(glm::mix(at(x0, y0), at(x0 + 1, y0), tx), glm::mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), tx), ty);
  }
  std::vector<EnvironmentImage> levels_;
};

// A GGX half vector about +z for the Hammersley point (i, n), roughness^2 = alpha.
glm::vec3 ggxHalfVector(uint32_t i, uint32_t n, float alpha) {
  const float u = (float(i) + 0.5f) / float(n), v = radicalInverse(i);
  const float phi = 2.0f * float(kPi) * v;
  const float cosTheta = std::sqrt((1.0f - u) / (1.0f + (alpha * alpha - 1.0f) * u));
  const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
  return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}

// An orthonormal frame with `n` as its z axis.
glm::mat3 frameAround(glm::vec3 n) {
  const glm::vec3 up = std::abs(n.z) < 0.999f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
  const glm::vec3 t = glm::normalize(glm::cross(up, n));
  return glm::mat3(t, glm::cross(n, t), n);
}

float ggxD(float nDotH, float alpha) {
  const float a2 = alpha * alpha;
  const float d = nDotH * nDotH * (a2 - 1.0f) + 1.0f;
  return a2 / (float(kPi) * d * d);
}

// One prefiltered level (roughness > 0): each texel the GGX lobe around its direction (n = v =
// r, as the split sum assumes), importance sampled; each sample reads the map's level whose
// texels cover the sample's share of the lobe (Krivanek and Colbert's filtered importance
// sampling), so a few dozen samples give no noise.
void prefilterLevel(const EquirectPyramid& pyramid, float roughness, uint32_t size, uint32_t samples,
                    std::vector<float>& out) {
  const float alpha = roughness * roughness;
  const EnvironmentImage& base = pyramid.level(0);
  const float texelSolidAngle = float(4.0 * kPi / (double(base.width) * base.height));
  out.assign(size_t(6) * size * size * 3, 0.0f);
  // The lobe's samples in the texel's frame, and the level each reads, are the same everywhere.
  struct Sample {
    glm::vec3 l;
    float weight, lod;
  };
  std::vector<Sample> lobe;
  for (uint32_t i = 0; i < samples; ++i) {
    const glm::vec3 h = ggxHalfVector(i, samples, alpha);
    const glm::vec3 l = 2.0f * h.z * h - glm::vec3(0, 0, 1);
    if (l.z <= 0.0f) continue;
    const float pdf = ggxD(h.z, alpha) * 0.25f;  // D (n.h) / (4 v.h), n = v
    const float sampleSolidAngle = 1.0f / (float(samples) * std::max(pdf, 1e-6f));
    const float lod = 0.5f * std::log2(sampleSolidAngle / texelSolidAngle);
    lobe.push_back({l, l.z, lod});
  }
  for (uint32_t face = 0; face < 6; ++face)
    for (uint32_t y = 0; y < size; ++y)
      for (uint32_t x = 0; x < size; ++x) {
        const glm::vec3 n = texelCentreDirection(face, float(x), float(y), size);
        const glm::mat3 frame = frameAround(n);
        glm::vec3 sum(0.0f);
        float weights = 0.0f;
        for (const Sample& s : lobe) {
          sum += pyramid.sample(frame * s.l, s.lod) * s.weight;
          weights += s.weight;
        }
        const glm::vec3 c = weights > 0.0f ? sum / weights : glm::vec3(0.0f);
        float* p = &out[((size_t(face) * size + y) * size + x) * 3];
        p[0] = c.r, p[1] = c.g, p[2] = c.b;
      }
}

// The map's radiance at each level-0 texel (roughness 0: a mirror), area-filtered from the
// pyramid's level whose texels are about the cube texel's size.
void mirrorLevel(const EquirectPyramid& pyramid, uint32_t size, std::vector<float>& out) {
  const EnvironmentImage& base = pyramid.level(0);
  const float cubeTexel = float(4.0 * kPi / (6.0 * size * size));
  const float texel = float(4.0 * kPi / (double(base.width) * base.height));
  const float lod = std::max(0.0f, 0.5f * std::log2(cubeTexel / texel));
  out.assign(size_t(6) * size * size * 3, 0.0f);
  for (uint32_t face = 0; face < 6; ++face)
    for (uint32_t y = 0; y < size; ++y)
      for (uint32_t x = 0; x < size; ++x) {
        const glm::vec3 c = pyramid.sample(texelCentreDirection(face, float(x), float(y), size),
                                           lod);
        float* p = &out[((size_t(face) * size + y) * size + x) * 3];
        p[0] = c.r, p[1] = c.g, p[2] = c.b;
      }
}

// The cube's face size, levels and samples per texel: 128 texels a face keep a 1k map's detail
// for glossy reflections; the rough levels are small.
constexpr uint32_t kCubeSize = 128;
constexpr uint32_t kCubeLevels = 8;
constexpr uint32_t kLobeSamples = 64;  // at level 1; each level after it 4 x (filtered importance sampling
                                       // with few samples blurred bright soft boxes: 31 dB against the
                                       // brute force on the studio head at 64 everywhere)
constexpr uint32_t kMaxLobeSamples = 2048;

// The irradiance cube: 32 texels a face hold the cosine convolution to under two percent of
// every normal's irradiance once the sun is out (16 were 6 % off on the studio, near the
// terminator of its other soft boxes); its sum runs over the map's 256 x 128 level (each texel
// a 1.4-degree box of the map's own power).
constexpr uint32_t kIrradianceSize = 32;

PrefilteredEnvironment prefilter(const EnvironmentImage& map) {
  PrefilteredEnvironment out;
  prefilterIrradiance(map, kIrradianceSize, out);
  prefilterSpecular(map, kCubeSize, kCubeLevels, out);
  return out;
}

// The map at most `maxWidth` wide (box-filtered halvings).
EnvironmentImage reduced(EnvironmentImage map, uint32_t maxWidth) {
  while (map.width > maxWidth) {
    const EquirectPyramid pyramid(map);
    map = pyramid.level(1);
  }
  return map;
}

}  // namespace

glm::vec3 equirectDirection(float u, float v) {
  const double phi = (double(u) - 0.5) * 2.0 * kPi;
  const double latitude = (0.5 - double(v)) * kPi;
  const double r = std::cos(latitude);
  return glm::vec3(float(r * std::cos(phi)), float(std::sin(latitude)), float(r * std::sin(phi)));
}

glm::vec2 equirectUv(glm::vec3 d) {
  const float u = float(std::atan2(double(d.z), double(d.x)) / (2.0 * kPi) + 0.5);
  const float v = float(0.5 - std::asin(std::clamp(double(d.y), -1.0, 1.0)) / kPi);
  return {u, v};
}

double equirectPixelSolidAngle(uint32_t y, uint32_t width, uint32_t height) {
  const double top = (0.5 - double(y) / height) * kPi, bottom = (0.5 - double(y + 1) / height) * kPi;
  return 2.0 * kPi / width * (std::sin(top) - std::sin(bottom));
}

std::optional<EnvironmentSun> extractSun(const EnvironmentImage& map, EnvironmentImage* removed) {
  if (removed) *removed = map;
  if (map.width == 0 || map.height == 0) return std::nullopt;
  const Measured m(map);
  const uint32_t peak = uint32_t(std::max_element(m.lum.begin(), m.lum.end()) - m.lum.begin());
  std::vector<float> sorted(m.lum);
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const float median = sorted[sorted.size() / 2];
  if (!(m.lum[peak] > kSunContrast * std::max(median, 1e-6f))) return std::nullopt;
  const std::vector<uint32_t> region = brightRegion(m, peak, kSunThreshold * m.lum[peak]);
  double solidAngle = 0.0;
  for (uint32_t i : region) solidAngle += m.rowSolidAngle[i / map.width];
  const double radius = std::sqrt(solidAngle / kPi);
  if (radius > kSunMaxRadius) return std::nullopt;
  // The sun is what the region holds beyond its surroundings; they fill its place.
  const glm::vec3 fill = surroundingColour(map, region);
  glm::dvec3 colour(0.0), direction(0.0);
  for (uint32_t i : region) {
    const uint32_t x = i % map.width, y = i / map.width;
    const double omega = m.rowSolidAngle[y];
    const glm::dvec3 excess = glm::max(glm::dvec3(map.at(x, y)) - glm::dvec3(fill), glm::dvec3(0.0)) * omega;
    colour += excess;
    const glm::vec3 d = equirectDirection((float(x) + 0.5f) / float(map.width), (float(y) + 0.5f) / float(map.height));
    direction += glm::dvec3(d) * glm::dot(excess, glm::dvec3(kLuma));
    if (removed) {
      float* p = &removed->rgb[size_t(i) * 3];
      const glm::vec3 kept = glm::min(map.at(x, y), fill);
      p[0] = kept.r, p[1] = kept.g, p[2] = kept.b;
    }
  }
  const double power = glm::dot(colour, glm::dvec3(kLuma));
  if (!(power > 0.0) || glm::length(direction) == 0.0) {
    if (removed) *removed = map;
    return std::nullopt;
  }
  EnvironmentSun sun;
  sun.direction = glm::vec3(glm::normalize(direction));
  sun.color = glm::vec3(colour / power);
  sun.power = float(power);
  sun.angularRadius = float(radius);
  return sun;
}

glm::vec3 cubeDirection(uint32_t face, float s, float t) {
  switch (face) {
    case 0: return glm::normalize(glm::vec3(1.0f, -t, -s));
    case 1: return glm::normalize(glm::vec3(-1.0f, -t, s));
    case 2: return glm::normalize(glm::vec3(s, 1.0f, t));
    case 3: return glm::normalize(glm::vec3(s, -1.0f, -t));
    case 4: return glm::normalize(glm::vec3(s, -t, 1.0f));
    default: return glm::normalize(glm::vec3(-s, -t, -1.0f));
  }
}

uint32_t cubeFaceOf(glm::vec3 d, float& s, float& t) {
  const glm::vec3 a = glm::abs(d);
  if (a.x >= a.y && a.x >= a.z) {
    s = (d.x > 0 ? -d.z : d.z) / a.x, t = -d.y / a.x;
    return d.x > 0 ? 0 : 1;
  }
  if (a.y >= a.z) {
    s = d.x / a.y, t = (d.y > 0 ? d.z : -d.z) / a.y;
    return d.y > 0 ? 2 : 3;
  }
  s = (d.z > 0 ? d.x : -d.x) / a.z, t = -d.y / a.z;
  return d.z > 0 ? 4 : 5;
}

void prefilterIrradiance(const EnvironmentImage& map, uint32_t size, PrefilteredEnvironment& out) {
  const EquirectPyramid pyramid(map);
  size_t level = 0;
  while (level + 1 < pyramid.levels() && pyramid.level(level).width > 256) ++level;
  const EnvironmentImage& small = pyramid.level(level);
  // The small level's pixels as directions with their radiance times solid angle, in separate
  // arrays so that the sum below vectorises.
  std::vector<float> dx, dy, dz, wr, wg, wb;
  for (uint32_t y = 0; y < small.height; ++y) {
    const float omega = float(equirectPixelSolidAngle(y, small.width, small.height));
    for (uint32_t x = 0; x < small.width; ++x) {
      const glm::vec3 d =
          equirectDirection((float(x) + 0.5f) / float(small.width), (float(y) + 0.5f) / float(small.height));
      const glm::vec3 c = small.at(x, y) * omega;
      dx.push_back(d.x), dy.push_back(d.y), dz.push_back(d.z), wr.push_back(c.r), wg.push_back(c.g), wb.push_back(c.b);
    }
  }
  out.irradianceSize = size;
  out.irradiance.assign(size_t(6) * size * size * 3, 0.0f);
  const size_t count = dx.size();
  auto faces = [&](uint32_t from, uint32_t to) {
    for (uint32_t face = from; face < to; ++face)
      for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
          const glm::vec3 n = texelCentreDirection(face, float(x), float(y), size);
          float r = 0.0f, g = 0.0f, b = 0.0f;
          for (size_t i = 0; i < count; ++i) {
            const float c = std::max(0.0f, n.x * dx[i] + n.y * dy[i] + n.z * dz[i]);
            r += wr[i] * c, g += wg[i] * c, b += wb[i] * c;
          }
          float* p = &out.irradiance[((size_t(face) * size + y) * size + x) * 3];
          p[0] = r / float(kPi), p[1] = g / float(kPi), p[2] = b / float(kPi);
        }
  };
  std::thread other(faces, 3u, 6u);
  faces(0, 3);
  other.join();
}

glm::vec3 sampleCubeLevel(std::span<const float> faces, uint32_t size, glm::vec3 n) {
  float s = 0.0f, t = 0.0f;
  const uint32_t face = cubeFaceOf(n, s, t);
  const float fx = (s * 0.5f + 0.5f) * float(size) - 0.5f, fy = (t * 0.5f + 0.5f) * float(size) - 0.5f;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float tx = fx - float(x0), ty = fy - float(y0);
  // Seamless, as a cube sampler filters: a texel past the face's edge is the texel of the
  // neighbouring face its direction falls in.
  auto at = [&](int x, int y) {
    uint32_t f = face;
    if (x < 0 || y < 0 || x >= int(size) || y >= int(size)) {
      float s2 = 0.0f, t2 = 0.0f;
      f = cubeFaceOf(texelCentreDirection(face, float(x), float(y), size),
                     s2, t2);
      x = int(std::floor((s2 * 0.5f + 0.5f) * float(size))), y = int(std::floor((t2 * 0.5f + 0.5f) * float(size)));
    }
    x = std::clamp(x, 0, int(size) - 1), y = std::clamp(y, 0, int(size) - 1);
    const float* p = &faces[((size_t(f) * size + uint32_t(y)) * size + uint32_t(x)) * 3];
    return glm::vec3(p[0], p[1], p[2]);
  };
  return glm::mix(glm::mix(at(x0, y0), at(x0 + 1, y0), tx), glm::mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), tx), ty);
}

glm::vec3 sampleIrradiance(const PrefilteredEnvironment& env, glm::vec3 n) {
  return sampleCubeLevel(env.irradiance, env.irradianceSize, n);
}

glm::vec3 irradianceAtMappedNormal(const PrefilteredEnvironment& env, glm::vec3 g, glm::vec3 n) {
  const glm::vec3 t1 =
      glm::normalize(glm::cross(std::abs(g.y) < 0.9f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(1.0f, 0.0f, 0.0f), g));
  const glm::vec3 t2 = glm::cross(g, t1);
  const float tilt = 0.25f, across = std::sin(tilt), along = std::cos(tilt);
  const glm::vec3 luminance(0.2126f, 0.7152f, 0.0722f);
  const glm::vec3 e0 = sampleIrradiance(env, g);
  const float l0 = std::max(glm::dot(e0, luminance), 1e-6f);
  const float l1 = glm::dot(sampleIrradiance(env, along * g + across * t1), luminance);
  const float l2 = glm::dot(sampleIrradiance(env, along * g + across * t2), luminance);
  const glm::vec3 slope = ((l1 - l0) * t1 + (l2 - l0) * t2) / (across * l0);
  return e0 * std::max(1.0f + glm::dot(slope, n - g), 0.0f);
}

std::vector<float> specularAtLod(const PrefilteredEnvironment& env, float lod, uint32_t& size) {
  const size_t last = env.cubeLevels.size() - 1;
  const float clamped = std::clamp(lod, 0.0f, float(last));
  const size_t level = std::min(size_t(clamped), last);
  const float toNext = clamped - float(level);
  size = env.levelSize(level);
  std::vector<float> out = env.cubeLevels[level];
  if (level == last || toNext == 0.0f) return out;
  const std::vector<float>& next = env.cubeLevels[level + 1];
  const uint32_t nextSize = env.levelSize(level + 1);
  for (uint32_t face = 0; face < 6; ++face)
    for (uint32_t y = 0; y < size; ++y)
      for (uint32_t x = 0; x < size; ++x) {
        const glm::vec3 d = texelCentreDirection(face, float(x), float(y), size);
        const glm::vec3 coarse = sampleCubeLevel(next, nextSize, d);
        float* p = &out[((size_t(face) * size + y) * size + x) * 3];
        for (int c = 0; c < 3; ++c) p[c] += (coarse[c] - p[c]) * toNext;
      }
  return out;
}

void prefilterSpecular(const EnvironmentImage& map, uint32_t cubeSize, uint32_t levels, PrefilteredEnvironment& out) {
  const EquirectPyramid pyramid(map);
  out.cubeSize = cubeSize;
  out.cubeLevels.assign(levels, {});
  mirrorLevel(pyramid, cubeSize, out.cubeLevels[0]);
  // The levels are independent: one thread each beside this one (the renderer's lavapipe
  // threads are busy with frames, but a prefilter runs on an import worker, once per map).
  std::vector<std::thread> workers;
  for (uint32_t level = 1; level < levels; ++level)
    workers.emplace_back([&, level] {
      // Each level a quarter of the texels of the one before: four times the samples per texel
      // for the same work, so the wide lobes of the small levels lose no bright detail.
      const uint32_t samples = std::min(kMaxLobeSamples, kLobeSamples << (2 * (level - 1)));
      prefilterLevel(pyramid, float(level) / float(levels - 1), out.levelSize(level), samples, out.cubeLevels[level]);
    });
  for (auto& w : workers) w.join();
}

std::shared_ptr<const Environment> makeEnvironment(EnvironmentImage map) {
  if (map.width == 0 || map.height == 0 || map.rgb.size() != size_t(map.width) * map.height * 3)
    throw std::invalid_argument("an environment map needs width x height RGB pixels");
  const auto started = std::chrono::steady_clock::now();
  auto env = std::make_shared<Environment>();
  EnvironmentImage withoutSun;
  env->sun = extractSun(map, &withoutSun);
  env->mapPower = Measured(map).power();
  env->extractedPower = Measured(withoutSun).power() + (env->sun ? env->sun->power : 0.0);
  env->withoutSun = prefilter(withoutSun);
  env->withSun = env->sun ? prefilter(map) : env->withoutSun;
  env->background = reduced(std::move(map), 2048);
  env->prefilterSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return env;
}

std::vector<float> dfgTable(uint32_t size) {
  constexpr uint32_t kSamples = 256;
  std::vector<float> out(size_t(size) * size * 2);
  for (uint32_t j = 0; j < size; ++j) {
    const float roughness = (float(j) + 0.5f) / float(size);
    const float alpha = roughness * roughness;
    // Schlick-Smith for image-based lighting: k = alpha / 2 (Karis 2013).
    const float k = alpha * 0.5f;
    for (uint32_t i = 0; i < size; ++i) {
      const float nDotV = (float(i) + 0.5f) / float(size);
      const glm::vec3 v(std::sqrt(1.0f - nDotV * nDotV), 0.0f, nDotV);
      float a = 0.0f, b = 0.0f;
      for (uint32_t s = 0; s < kSamples; ++s) {
        const glm::vec3 h = ggxHalfVector(s, kSamples, alpha);
        const glm::vec3 l = 2.0f * glm::dot(v, h) * h - v;
        const float nDotL = l.z, nDotH = h.z, vDotH = std::max(glm::dot(v, h), 0.0f);
        if (nDotL <= 0.0f) continue;
        const float g = (nDotL / (nDotL * (1.0f - k) + k)) * (nDotV / (nDotV * (1.0f - k) + k));
        const float visibility = g * vDotH / (nDotH * nDotV);
        const float fresnel = std::pow(1.0f - vDotH, 5.0f);
        a += (1.0f - fresnel) * visibility;
        b += fresnel * visibility;
      }
      out[(size_t(j) * size + i) * 2] = a / float(kSamples);
      out[(size_t(j) * size + i) * 2 + 1] = b / float(kSamples);
    }
  }
  return out;
}

}  // namespace sss
