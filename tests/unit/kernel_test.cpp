// SSS kernels: the published 11-tap table, the run-time kernel construction, and d'Eon's
// six-Gaussian profile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sss_kernel.h"

namespace {

glm::dvec3 weightSum(const std::vector<sss::KernelTap>& k) {
  glm::dvec3 s(0.0);
  for (const sss::KernelTap& t : k) s += glm::dvec3(t.weight);
  return s;
}

// Every +o tap has a -o twin with the same weights.
void expectSymmetric(const std::vector<sss::KernelTap>& k) {
  for (const sss::KernelTap& t : k) {
    auto twin = std::find_if(k.begin(), k.end(), [&](const sss::KernelTap& u) {
      return std::abs(u.offset + t.offset) < 1e-6f;
    });
    ASSERT_NE(twin, k.end()) << "no tap at " << -t.offset;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(twin->weight[c], t.weight[c], 1e-6f);
  }
}

TEST(KernelTest, PublishedTableSumsToOne) {
  const auto k = sss::separableKernelQuality0();
  ASSERT_EQ(k.size(), 11u);
  EXPECT_EQ(k[0].offset, 0.0f);
  const glm::dvec3 s = weightSum(k);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s[c], 1.0, 1e-5) << c;
  expectSymmetric(k);
}

TEST(KernelTest, ComputedKernelsSumToOneAndAreSymmetric) {
  for (int n : {11, 17, 25}) {
    const auto k = sss::computeSeparableKernel(n);
    ASSERT_EQ(k.size(), size_t(n));
    EXPECT_EQ(k[0].offset, 0.0f) << n;
    const glm::dvec3 s = weightSum(k);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s[c], 1.0, 1e-5) << n << " taps, channel " << c;
    expectSymmetric(k);
    const float range = n > 20 ? 3.0f : 2.0f;
    float maxOffset = 0.0f;
    for (const auto& t : k) maxOffset = std::max(maxOffset, std::abs(t.offset));
    EXPECT_FLOAT_EQ(maxOffset, range) << n;
  }
}

TEST(KernelTest, SeventeenTapOffsetsMatchNotes) {
  // Offsets listed in the notes for 17 taps, in the construction's order after the centre.
  const float expected[] = {-2.0f,    -1.53125f, -1.125f,  -0.78125f, -0.5f,    -0.28125f,
                            -0.125f,  -0.03125f, 0.03125f, 0.125f,    0.28125f, 0.5f,
                            0.78125f, 1.125f,    1.53125f, 2.0f};
  const auto k = sss::computeSeparableKernel(17);
  ASSERT_EQ(k.size(), 17u);
  EXPECT_EQ(k[0].offset, 0.0f);
  for (size_t i = 0; i < 16; ++i) EXPECT_NEAR(k[i + 1].offset, expected[i], 1e-6f) << i;
}

TEST(KernelTest, ComputedElevenTapsMatchPublishedTable) {
  const auto published = sss::separableKernelQuality0();
  const auto computed = sss::computeSeparableKernel(11);
  ASSERT_EQ(published.size(), computed.size());
  float maxDev = 0.0f;
  for (size_t i = 0; i < published.size(); ++i) {
    EXPECT_NEAR(computed[i].offset, published[i].offset, 1e-6f) << "tap " << i;
    for (int c = 0; c < 3; ++c) {
      maxDev = std::max(maxDev, std::abs(computed[i].weight[c] - published[i].weight[c]));
      EXPECT_NEAR(computed[i].weight[c], published[i].weight[c], 1e-3f)
          << "tap " << i << " channel " << c;
    }
  }
  RecordProperty("max_weight_deviation", std::to_string(maxDev));
  std::printf("computed vs published 11-tap kernel: max weight deviation %.3g\n", maxDev);
}

TEST(KernelTest, StrengthZeroIsIdentity) {
  const auto k = sss::computeSeparableKernel(11, glm::vec3(0.0f));
  EXPECT_EQ(k[0].weight, glm::vec3(1.0f));
  for (size_t i = 1; i < k.size(); ++i) EXPECT_EQ(k[i].weight, glm::vec3(0.0f));
}

TEST(KernelTest, SmallerFalloffIsNarrower) {
  // Green and blue have smaller default falloffs than red: less weight leaves the centre.
  const auto k = sss::computeSeparableKernel(25, glm::vec3(1.0f));
  EXPECT_LT(k[0].weight.r, k[0].weight.g);
  EXPECT_LT(k[0].weight.g, k[0].weight.b);
}

TEST(KernelTest, RejectsBadSampleCounts) {
  EXPECT_THROW(sss::computeSeparableKernel(1), std::invalid_argument);
  EXPECT_THROW(sss::computeSeparableKernel(10), std::invalid_argument);
}

TEST(KernelTest, SixGaussianChannelsSumToOne) {
  const auto& p = sss::sixGaussianProfile();
  glm::dvec3 s(0.0);
  for (const auto& g : p) s += glm::dvec3(g.weight);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s[c], 1.0, 1e-6) << c;
  EXPECT_FLOAT_EQ(p.front().variance, 0.0064f);
  EXPECT_FLOAT_EQ(p.back().variance, 7.41f);
  for (size_t i = 1; i < p.size(); ++i) EXPECT_GT(p[i].variance, p[i - 1].variance);
}

TEST(KernelTest, SixGaussianRedScattersFarthest) {
  // Red light travels farthest in skin: more of its weight sits in the wide Gaussians.
  double red = 0.0, blue = 0.0;
  for (const auto& g : sss::sixGaussianProfile()) {
    if (g.variance >= 0.5f) {
      red += g.weight.r;
      blue += g.weight.b;
    }
  }
  EXPECT_GT(red, blue);
  EXPECT_GT(red, 0.5);
}

}  // namespace
