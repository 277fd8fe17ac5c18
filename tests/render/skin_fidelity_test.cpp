// Rendering tests of the skin-fidelity features (normal and specular maps, Kelemen specular,
// shadowed three-point lighting, transmittance, halo-free SSS, runtime kernels, tone mapping),
// each switched on and off through the parameters, with the validation layer on.
#include <algorithm>
#include <cmath>
#include <string>

#include "render_fixture.h"

namespace sss::test {
namespace {

using SkinFidelity = RenderTest;

// Sum of |Laplacian| of luminance over pixels where `mask` holds: high-frequency detail.
double detail(const Image& img, const std::vector<uint8_t>& mask) {
  double sum = 0;
  for (uint32_t y = 1; y + 1 < img.height; ++y)
    for (uint32_t x = 1; x + 1 < img.width; ++x) {
      if (mask[size_t(y) * img.width + x] < 128) continue;
      int c = lum(img.px(x, y));
      sum += std::abs(4 * c - lum(img.px(x - 1, y)) - lum(img.px(x + 1, y)) - lum(img.px(x, y - 1)) -
                      lum(img.px(x, y + 1)));
    }
  return sum;
}

double meanAbsDiff(const Image& a, const Image& b, const std::vector<uint8_t>& mask, int channel = -1) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] < 128) continue;
    for (int c = 0; c < 3; ++c)
      if (channel < 0 || c == channel) sum += std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
    ++n;
  }
  return sum / double(std::max<size_t>(n, 1));
}

TEST_F(SkinFidelity, NormalMapAddsDetailOnSkinOnly) {
  // Close up, in the specular channel, where pores and wrinkles show most.
  const std::string open = R"({"camera":{"distance":0.3},"debug":{"view":"specular"},"bloom":{"enabled":false},)"
                           R"("scene":{"sphere":true,"teapot":true})";
  const uint32_t w = 384, h = 216;
  Image flat = render(open + R"(,"skin":{"normal_strength":0}})", w, h);
  Image mapped = render(open + R"(,"skin":{"normal_strength":1}})", w, h);
  Classes cls = classify(open, w, h);
  EXPECT_GT(detail(mapped, cls.matte), 1.3 * detail(flat, cls.matte));
  for (size_t i = 0; i < cls.matte.size(); ++i) {
    if (cls.matte[i] >= 128) continue;
    ASSERT_TRUE(std::equal(&flat.rgba[i * 4], &flat.rgba[i * 4 + 4], &mapped.rgba[i * 4]))
        << "the normal map touched a non-skin pixel";
  }
}

TEST_F(SkinFidelity, SpecularMapAndBrdfsChangeTheSpecular) {
  Image withMap = render(R"({"debug":{"view":"specular"}})");
  Image without = render(R"({"debug":{"view":"specular"},"skin":{"specular_map":false}})");
  Image kelemen = render(R"({"debug":{"view":"specular"},"skin":{"brdf":"kelemen"}})");
  Image blinn = render(R"({"debug":{"view":"specular"},"skin":{"brdf":"blinn_phong"}})");
  EXPECT_FALSE(withMap == without);
  EXPECT_FALSE(kelemen == withMap);
  EXPECT_FALSE(kelemen == blinn);
  // The specular map is normalised to mean 1: it moves highlights around, it does not dim them all.
  auto mean = [](const Image& img) {
    double s = 0;
    for (size_t i = 0; i < img.rgba.size(); i += 4) s += lum(&img.rgba[i]);
    return s;
  };
  EXPECT_GT(mean(withMap), 0.5 * mean(without));
  EXPECT_LT(mean(withMap), 2.0 * mean(without));
}

// A light from the side and front casts the nose's shadow onto the far cheek; moved to the
// other side, the shadow moves with it.
TEST_F(SkinFidelity, ShadowsAppearAndMoveWithTheLight) {
  const uint32_t w = 256, h = 144;
  auto shadowCentroidX = [&](const std::string& position) {
    std::string base = R"({"lights":[],"sss":{"transmittance":false},"bloom":{"enabled":false},"light":{"position":)" + position;
    Image lit = render(base + R"(,"shadow":false}})", w, h);
    Image shadowed = render(base + R"(,"shadow":true}})", w, h);
    double sumX = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x)
        if (lum(shadowed.px(x, y)) + 15 < lum(lit.px(x, y))) {
          sumX += x;
          ++n;
        }
    EXPECT_GT(n, 100u) << "no shadow for a light at " << position;
    return sumX / double(std::max<size_t>(n, 1));
  };
  double fromRight = shadowCentroidX("[0.45,0.1,0.3]");
  double fromLeft = shadowCentroidX("[-0.45,0.1,0.3]");
  EXPECT_LT(fromRight, w / 2.0) << "light on +x (image right) throws shadows to the left";
  EXPECT_GT(fromLeft, w / 2.0);
}

TEST_F(SkinFidelity, SphereCastsAShadowOntoTheHead) {
  const uint32_t w = 256, h = 144;
  std::string base = R"({"lights":[],"bloom":{"enabled":false},"light":{"position":[-0.6,0.0,0.2]},"scene":{"sphere":)";
  Image without = render(base + "false}}", w, h);
  Image with = render(base + "true}}", w, h);
  Classes cls = classify(base + "true}", w, h);
  size_t darker = 0;
  for (size_t i = 0; i < cls.matte.size(); ++i)
    if (cls.matte[i] >= 128 && lum(&with.rgba[i * 4]) + 15 < lum(&without.rgba[i * 4])) ++darker;
  EXPECT_GT(darker, 100u) << "skin pixels shadowed by the sphere";
}

// A light behind the ear, seen from the front-right: with transmittance the ear glows red.
TEST_F(SkinFidelity, BackLitEarIsRedderWithTransmittance) {
  const uint32_t w = 320, h = 180;
  std::string base = R"({"camera":{"yaw":70},"lights":[],"light":{"position":[0.25,0.05,-0.35],"intensity":6},)"
                     R"("bloom":{"enabled":false},"sss":{"transmittance":)";
  Image on = render(base + "true}}", w, h);
  Image off = render(base + "false}}", w, h);
  Classes cls = classify(base + "true}", w, h);
  double red = 0, blue = 0;
  for (size_t i = 0; i < cls.matte.size(); ++i) {
    if (cls.matte[i] < 128) continue;
    red += std::max(0, int(on.rgba[i * 4]) - int(off.rgba[i * 4]));
    blue += std::max(0, int(on.rgba[i * 4 + 2]) - int(off.rgba[i * 4 + 2]));
  }
  EXPECT_GT(red, 2000.0) << "transmitted light must show";
  EXPECT_GT(red, 2.0 * blue) << "and be red: d'Eon's profile keeps red over distance";
}

// Follow surface: sphere and background pixels are untouched either way (SSS only writes
// skin), and skin next to them no longer takes their colour — the seed's halo is gone.
TEST_F(SkinFidelity, FollowSurfaceRemovesTheHalo) {
  const uint32_t w = 256, h = 144;
  // post.aa none: FXAA would blend the skin's changed outline into the sphere and background.
  std::string base = R"({"camera":{"yaw":-28},"scene":{"sphere":true},"bloom":{"enabled":false},"post":{"aa":"none"},"sss":{)";
  Image off = render(base + R"("enabled":false}})", w, h);
  Image follow = render(base + R"("follow_surface":true}})", w, h);
  Image seed = render(base + R"("follow_surface":false}})", w, h);
  Classes cls = classify(R"({"camera":{"yaw":-28},"scene":{"sphere":true},"bloom":{"enabled":false})", w, h);
  size_t nonSkin = 0;
  for (size_t i = 0; i < cls.matte.size(); ++i) {
    if (cls.matte[i] >= 128) continue;
    ++nonSkin;
    ASSERT_TRUE(std::equal(&off.rgba[i * 4], &off.rgba[i * 4 + 4], &follow.rgba[i * 4])) << "pixel " << i;
    ASSERT_TRUE(std::equal(&off.rgba[i * 4], &off.rgba[i * 4 + 4], &seed.rgba[i * 4])) << "pixel " << i;
  }
  EXPECT_GT(nonSkin, 1000u);
  // Where the two differ is the halo: at skin pixels next to non-skin ones, not inside the skin.
  auto nearNonSkin = [&](uint32_t x, uint32_t y, int r) {
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        int xx = int(x) + dx, yy = int(y) + dy;
        if (xx < 0 || yy < 0 || xx >= int(w) || yy >= int(h)) continue;
        if (cls.matte[size_t(yy) * w + xx] < 128) return true;
      }
    return false;
  };
  double edge = 0, inner = 0;
  size_t nEdge = 0, nInner = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      size_t i = size_t(y) * w + x;
      if (cls.matte[i] < 128) continue;
      double d = std::abs(lum(&seed.rgba[i * 4]) - lum(&follow.rgba[i * 4]));
      if (nearNonSkin(x, y, 2)) {
        edge += d;
        ++nEdge;
      } else if (!nearNonSkin(x, y, 12)) {
        inner += d;
        ++nInner;
      }
    }
  ASSERT_GT(nEdge, 100u);
  ASSERT_GT(nInner, 1000u);
  edge /= nEdge;
  inner /= nInner;
  EXPECT_GT(edge, 1.5) << "the seed's blur pulls non-skin colour into the skin's edge";
  EXPECT_GT(edge, 3.0 * inner) << "edge " << edge << " inner " << inner;
}

// The kernel is computed at run time; more taps reach further (+-3 mm for 25) and come closer
// to the full six-Gaussian profile.
TEST_F(SkinFidelity, LargerKernelsConvergeTowardsSixGaussians) {
  const uint32_t w = 256, h = 144;
  std::string base = R"({"bloom":{"enabled":false},"debug":{"view":"diffuse"},"sss":{"transmittance":false,)";
  Image six = render(base + R"("mode":"six_gaussian"}})", w, h);
  Image k11 = render(base + R"("samples":11}})", w, h);
  Image k17 = render(base + R"("samples":17}})", w, h);
  Image k25 = render(base + R"("samples":25}})", w, h);
  Classes cls = classify(R"({"bloom":{"enabled":false})", w, h);
  double d11 = meanAbsDiff(k11, six, cls.matte), d17 = meanAbsDiff(k17, six, cls.matte),
         d25 = meanAbsDiff(k25, six, cls.matte);
  EXPECT_FALSE(k11 == k25);
  EXPECT_LT(d25, d11) << "11: " << d11 << " 17: " << d17 << " 25: " << d25;
}

TEST_F(SkinFidelity, ToneMappingAndExposure) {
  Image reinhard = render(R"({"post":{"tonemap":"reinhard"}})");
  Image filmic = render(R"({"post":{"tonemap":"filmic"}})");
  Image bright = render(R"({"post":{"exposure":2.0}})");
  EXPECT_FALSE(reinhard == filmic);
  EXPECT_GT(lum(bright.px(96, 40)), lum(reinhard.px(96, 40)));
}

TEST_F(SkinFidelity, ShadowMapSizeIsAParameterAndCounted) {
  auto target = renderer().createTarget(64, 36);
  renderer().render(*target, paramsFrom(R"({"shadows":{"map_size":256}})"));
  uint64_t small = target->deviceMemoryBytes();
  renderer().render(*target, paramsFrom(R"({"shadows":{"map_size":1024}})"));
  uint64_t large = target->deviceMemoryBytes();
  EXPECT_GE(large - small, 2u * (1024u * 1024u - 256u * 256u) * 4u) << "two shadowed lights by default";
}

}  // namespace
}  // namespace sss::test
