// HDR environments on the CPU (renderer/environment.h): the direction convention, the
// irradiance cube against numerically integrated irradiance, the sun's extraction on the shared maps (found where
// there is one, none where there is not, power conserved), the prefiltered cube in a uniform
// environment, and the split-sum table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include <stb_image.h>

#include "environment.h"
#include "scene/assets.h"

namespace sss {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

EnvironmentImage uniformMap(uint32_t w, uint32_t h, float radiance) {
  return {w, h, std::vector<float>(size_t(w) * h * 3, radiance)};
}

EnvironmentImage sharedMap(const char* file) {
  const auto path = resolveAssetDir(std::nullopt) / "hdri" / file;
  int w = 0, h = 0, n = 0;
  float* data = stbi_loadf(path.c_str(), &w, &h, &n, 3);
  if (!data) throw std::runtime_error("cannot read " + path.string() + ": run .ci/setup (it copies the HDRIs)");
  EnvironmentImage map{uint32_t(w), uint32_t(h), std::vector<float>(data, data + size_t(w) * h * 3)};
  stbi_image_free(data);
  return map;
}

// E(n) / pi by summing every pixel: (1 / pi) sum L max(0, n.w) dw. (Plain arrays: this suite is
// built without optimisation, and glm's calls per pixel made it take seconds.)
struct PixelTable {
  std::vector<float> x, y, z, r, g, b;  // direction, radiance times solid angle
  explicit PixelTable(const EnvironmentImage& map) {
    for (uint32_t py = 0; py < map.height; ++py) {
      const float omega = float(equirectPixelSolidAngle(py, map.width, map.height));
      for (uint32_t px = 0; px < map.width; ++px) {
        const glm::vec3 d = equirectDirection((px + 0.5f) / map.width, (py + 0.5f) / map.height);
        const float* c = &map.rgb[(size_t(py) * map.width + px) * 3];
        x.push_back(d.x), y.push_back(d.y), z.push_back(d.z);
        r.push_back(c[0] * omega), g.push_back(c[1] * omega), b.push_back(c[2] * omega);
      }
    }
  }
};
glm::vec3 integratedIrradiance(const PixelTable& t, glm::vec3 n) {
  double sr = 0, sg = 0, sb = 0;
  const float nx = n.x, ny = n.y, nz = n.z;
  const size_t count = t.x.size();
  for (size_t i = 0; i < count; ++i) {
    const float c = nx * t.x[i] + ny * t.y[i] + nz * t.z[i];
    if (c > 0.0f) sr += t.r[i] * c, sg += t.g[i] * c, sb += t.b[i] * c;
  }
  return glm::vec3(float(sr), float(sg), float(sb)) / kPi;
}

std::vector<glm::vec3> testNormals() {
  std::vector<glm::vec3> out;
  for (int i = 0; i < 26; ++i) {
    const float y = 1.0f - 2.0f * (i + 0.5f) / 26.0f, r = std::sqrt(1.0f - y * y), phi = 2.39996f * i;
    out.push_back({r * std::cos(phi), y, r * std::sin(phi)});
  }
  return out;
}

TEST(Environment, DirectionsFollowTheProtocolsConvention) {
  // u = atan2(z, x) / 2pi + 0.5, v = 0.5 - asin(y) / pi.
  EXPECT_NEAR(equirectUv({1, 0, 0}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(equirectUv({0, 0, 1}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(equirectUv({0, 0, -1}).x, 0.25f, 1e-6f);
  EXPECT_NEAR(equirectUv({0, 1, 0}).y, 0.0f, 1e-6f);
  EXPECT_NEAR(equirectUv({0, -1, 0}).y, 1.0f, 1e-6f);
  for (float u : {0.1f, 0.37f, 0.5f, 0.9f})
    for (float v : {0.05f, 0.3f, 0.5f, 0.8f}) {
      const glm::vec2 back = equirectUv(equirectDirection(u, v));
      EXPECT_NEAR(back.x, u, 1e-5f);
      EXPECT_NEAR(back.y, v, 1e-5f);
    }
  double total = 0.0;
  for (uint32_t y = 0; y < 64; ++y) total += 128 * equirectPixelSolidAngle(y, 128, 64);
  EXPECT_NEAR(total, 4.0 * std::numbers::pi, 1e-9);
}

TEST(Environment, AUniformEnvironmentLightsAWhiteSurfaceToItsRadiance) {
  PrefilteredEnvironment env;
  prefilterIrradiance(uniformMap(256, 128, 1.0f), 16, env);
  for (glm::vec3 n : testNormals()) EXPECT_NEAR(sampleIrradiance(env, n).g, 1.0f, 2e-3f) << n.x << "," << n.y << "," << n.z;
}

TEST(Environment, CubeFacesRoundTripTheirDirections) {
  for (uint32_t face = 0; face < 6; ++face)
    for (float s : {-0.9f, -0.2f, 0.3f, 0.8f})
      for (float t : {-0.7f, 0.1f, 0.6f}) {
        float s2 = 0, t2 = 0;
        EXPECT_EQ(cubeFaceOf(cubeDirection(face, s, t), s2, t2), face);
        EXPECT_NEAR(s2, s, 1e-5f);
        EXPECT_NEAR(t2, t, 1e-5f);
      }
}

// The irradiance cube against the cosine integral over every pixel of the map, within 2 % of
// each normal's irradiance for every normal of a set, with the sun taken out (what "auto"
// lights with), for each shared map. With the sun left in ("off"), a compact light of most of
// the map's power puts a sharp terminator into the irradiance that 32 texels a face smooth:
// within 2 % of the mean irradiance there. (Third-order SH, tried first, were 21 % off on the
// studio, 4.3 % on the sunset and 2.3 % on the city square, of the mean: a few bright sources
// need more than nine coefficients.)
TEST(Environment, IrradianceMatchesNumericalIntegrationOnTheSharedMaps) {
  for (const char* file : {"studio_small_03_1k.hdr", "venice_sunset_1k.hdr", "potsdamer_platz_1k.hdr"}) {
    const EnvironmentImage map = sharedMap(file);
    EnvironmentImage withoutSun;
    extractSun(map, &withoutSun);
    for (bool sunIn : {false, true}) {
      SCOPED_TRACE(std::string(file) + (sunIn ? ", sun left in" : ", sun taken out"));
      const EnvironmentImage& m = sunIn ? map : withoutSun;
      PrefilteredEnvironment env;
      prefilterIrradiance(m, 32, env);
      const PixelTable table(m);
      std::vector<glm::vec3> exact;
      float mean = 0.0f;
      for (glm::vec3 n : testNormals()) mean += exact.emplace_back(integratedIrradiance(table, n)).g;
      mean /= float(exact.size());
      float worst = 0.0f, worstOfMean = 0.0f;
      for (size_t i = 0; i < exact.size(); ++i) {
        const glm::vec3 approx = sampleIrradiance(env, testNormals()[i]);
        for (int c = 0; c < 3; ++c) {
          worst = std::max(worst, std::abs(approx[c] - exact[i][c]) / std::max(exact[i][c], 1e-4f));
          worstOfMean = std::max(worstOfMean, std::abs(approx[c] - exact[i][c]) / mean);
        }
      }
      std::printf("%s%s: irradiance within %.2f %% of each normal's, %.2f %% of the mean\n", file,
                  sunIn ? " (sun left in)" : "", 100.0 * worst, 100.0 * worstOfMean);
      EXPECT_LT(sunIn ? worstOfMean : worst, 0.02f);
    }
  }
}

// What the G-buffer gives skin at a normal map's normal n (the cube at the geometric normal g,
// read per vertex, and its slope over the tilt n - g) against the cosine integral at n, for
// normals tilted 7.5 and 15 degrees from each test normal four ways, with the sun taken out, on
// the shared maps; against the cube at g alone, which leaves the tilt out.
TEST(Environment, IrradianceAtAMappedNormalFollowsItsTilt) {
  for (const char* file : {"studio_small_03_1k.hdr", "venice_sunset_1k.hdr", "potsdamer_platz_1k.hdr"}) {
    SCOPED_TRACE(file);
    EnvironmentImage withoutSun;
    extractSun(sharedMap(file), &withoutSun);
    PrefilteredEnvironment env;
    prefilterIrradiance(withoutSun, 32, env);
    const PixelTable table(withoutSun);
    float mean = 0.0f;
    for (glm::vec3 n : testNormals()) mean += integratedIrradiance(table, n).g;
    mean /= float(testNormals().size());
    float worst = 0.0f, worstUntilted = 0.0f;
    double squares = 0.0, squaresUntilted = 0.0;
    int count = 0;
    for (glm::vec3 g : testNormals()) {
      const glm::vec3 t = glm::normalize(glm::cross(std::abs(g.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0), g));
      const glm::vec3 b = glm::cross(g, t);
      for (float degrees : {7.5f, 15.0f})
        for (int k = 0; k < 4; ++k) {
          const float a = glm::radians(degrees), phi = float(k) * kPi / 2.0f;
          const glm::vec3 n = glm::normalize(g * std::cos(a) + (t * std::cos(phi) + b * std::sin(phi)) * std::sin(a));
          const glm::vec3 exact = integratedIrradiance(table, n);
          const glm::vec3 mapped = irradianceAtMappedNormal(env, g, n), untilted = sampleIrradiance(env, g);
          for (int c = 0; c < 3; ++c) {
            const float error = std::abs(mapped[c] - exact[c]) / mean, errorUntilted = std::abs(untilted[c] - exact[c]) / mean;
            worst = std::max(worst, error), worstUntilted = std::max(worstUntilted, errorUntilted);
            squares += double(error) * error, squaresUntilted += double(errorUntilted) * errorUntilted, ++count;
          }
        }
    }
    const double rms = std::sqrt(squares / count), rmsUntilted = std::sqrt(squaresUntilted / count);
    std::printf("%s: irradiance at a mapped normal off by %.2f %% of the mean (rms; worst %.2f %%), the geometric "
                "normal's alone by %.2f %% (worst %.2f %%)\n",
                file, 100.0 * rms, 100.0 * worst, 100.0 * rmsUntilted, 100.0 * worstUntilted);
    EXPECT_LT(rms, 0.5 * rmsUntilted);
    EXPECT_LT(worst, worstUntilted);
  }
}

TEST(Environment, TheSunOfTheSunsetIsFoundNearTheHorizonAndPowerIsConserved) {
  const EnvironmentImage map = sharedMap("venice_sunset_1k.hdr");
  EnvironmentImage removed;
  const auto sun = extractSun(map, &removed);
  ASSERT_TRUE(sun);
  EXPECT_LT(std::abs(std::asin(sun->direction.y)), 0.2f) << "a low sun";
  EXPECT_LT(sun->angularRadius, 2.0f * kPi / 180.0f);
  EXPECT_GT(sun->color.r, sun->color.b) << "a warm sun";
  const auto env = makeEnvironment(map);
  EXPECT_NEAR(env->extractedPower / env->mapPower, 1.0, 0.01);
  // Its place is filled by the sky around it: no pixel of the removed map is near the sun's peak.
  float peak = 0.0f, removedPeak = 0.0f;
  for (size_t i = 0; i < map.rgb.size(); ++i) peak = std::max(peak, map.rgb[i]), removedPeak = std::max(removedPeak, removed.rgb[i]);
  EXPECT_LT(removedPeak, 0.1f * peak);
}

TEST(Environment, TheStudiosMainSoftBoxIsItsSunAndTheCitySquareHasNone) {
  const auto studio = extractSun(sharedMap("studio_small_03_1k.hdr"));
  ASSERT_TRUE(studio);
  EXPECT_GT(studio->direction.y, 0.3f) << "the soft box hangs above";
  EXPECT_FALSE(extractSun(sharedMap("potsdamer_platz_1k.hdr"))) << "soft daylight, no sun disc";
  EXPECT_FALSE(extractSun(uniformMap(64, 32, 1.0f)));
}

TEST(Environment, PrefilteredCubeOfAUniformEnvironmentIsUniformAtEveryRoughness) {
  PrefilteredEnvironment out;
  prefilterSpecular(uniformMap(256, 128, 2.0f), 16, 5, out);
  ASSERT_EQ(out.cubeLevels.size(), 5u);
  for (size_t level = 0; level < out.cubeLevels.size(); ++level) {
    ASSERT_EQ(out.cubeLevels[level].size(), size_t(6) * out.levelSize(level) * out.levelSize(level) * 3);
    for (float v : out.cubeLevels[level]) ASSERT_NEAR(v, 2.0f, 1e-3f) << "level " << level;
  }
}

TEST(Environment, PrefilteredCubeFindsABrightSpotInTheRightFace) {
  EnvironmentImage map = uniformMap(256, 128, 0.0f);
  // A bright patch towards +x (u = 0.5, v = 0.5).
  for (uint32_t y = 62; y < 66; ++y)
    for (uint32_t x = 126; x < 130; ++x) map.rgb[(size_t(y) * 256 + x) * 3] = 100.0f;
  PrefilteredEnvironment out;
  prefilterSpecular(map, 16, 3, out);
  const auto& mirror = out.cubeLevels[0];
  auto texel = [&](uint32_t face, uint32_t x, uint32_t y) { return mirror[((size_t(face) * 16 + y) * 16 + x) * 3]; };
  EXPECT_GT(texel(0, 8, 8), 1.0f) << "+x face centre";
  EXPECT_EQ(texel(1, 8, 8), 0.0f) << "-x face centre";
}

// What the G-buffer reads the skin's specular from (specularAtLod): at each texel centre of
// level floor(lod), a trilinear read of the chain there, the finer level's texel and the
// coarser level filtered at its direction (across the faces' edges as a cube sampler does).
TEST(Environment, TheCubeAtOneLevelOfDetailIsATrilinearReadOfTheChain) {
  EnvironmentImage map = uniformMap(256, 128, 0.5f);
  for (uint32_t y = 40; y < 70; ++y)
    for (uint32_t x = 100; x < 140; ++x) map.rgb[(size_t(y) * 256 + x) * 3 + 1] = 20.0f;  // green, near +x
  PrefilteredEnvironment chain;
  prefilterSpecular(map, 16, 4, chain);
  uint32_t size = 0;
  EXPECT_EQ(specularAtLod(chain, 1.0f, size), chain.cubeLevels[1]) << "a whole lod is its level";
  EXPECT_EQ(size, 8u);
  EXPECT_EQ(specularAtLod(chain, 9.0f, size), chain.cubeLevels[3]) << "past the last level";
  EXPECT_EQ(size, 2u);
  EXPECT_EQ(specularAtLod(chain, -1.0f, size), chain.cubeLevels[0]);
  const std::vector<float> at = specularAtLod(chain, 1.25f, size);
  ASSERT_EQ(size, 8u);
  ASSERT_EQ(at.size(), chain.cubeLevels[1].size());
  int differing = 0;
  for (uint32_t face = 0; face < 6; ++face)
    for (uint32_t y = 0; y < 8; ++y)
      for (uint32_t x = 0; x < 8; ++x) {
        const glm::vec3 d = cubeDirection(face, (float(x) + 0.5f) / 4.0f - 1.0f, (float(y) + 0.5f) / 4.0f - 1.0f);
        const glm::vec3 fine = sampleCubeLevel(chain.cubeLevels[1], 8, d);
        const glm::vec3 coarse = sampleCubeLevel(chain.cubeLevels[2], 4, d);
        const glm::vec3 expected = fine + (coarse - fine) * 0.25f;
        const float* got = &at[((size_t(face) * 8 + y) * 8 + x) * 3];
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], expected[c], 1e-4f * (1.0f + expected[c])) << face << " " << x << " " << y;
        differing += std::abs(coarse.g - fine.g) > 0.01f;
      }
  EXPECT_GT(differing, 10) << "the two levels differ where the patch is, so the blend is seen";
}

TEST(Environment, SplitSumTableHoldsTheDirectionalAlbedo) {
  const auto table = dfgTable(32);
  ASSERT_EQ(table.size(), 32u * 32u * 2u);
  // Smooth and seen head-on, GGX reflects all of F0 (A ~ 1, B ~ 0); every entry is an energy
  // fraction, and a rough surface reflects less of it (the single-scatter loss).
  EXPECT_NEAR(table[(0 * 32 + 31) * 2], 1.0f, 0.03f);
  EXPECT_LT(table[(0 * 32 + 31) * 2 + 1], 0.03f);
  for (size_t i = 0; i < table.size(); i += 2) {
    EXPECT_GE(table[i], 0.0f);
    EXPECT_LE(table[i] + table[i + 1], 1.0f + 1e-3f);
  }
  EXPECT_LT(table[(31 * 32 + 16) * 2] + table[(31 * 32 + 16) * 2 + 1], 0.9f);
}

}  // namespace
}  // namespace sss
