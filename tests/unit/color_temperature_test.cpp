// Colour temperature: the Kim et al. Planckian-locus fit against published chromaticities, and
// the linear-sRGB colours it gives.
#include "color_temperature.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace {

struct LocusPoint {
  double kelvin, x, y;
};

// CIE 1931 xy of the Planckian locus (published tables; e.g. Wyszecki & Stiles).
constexpr LocusPoint kLocus[] = {
    {2000.0, 0.5267, 0.4133},
    {3000.0, 0.4369, 0.4041},
    {5000.0, 0.3451, 0.3516},
    {6500.0, 0.3135, 0.3236},
};

TEST(ColorTemperatureTest, MatchesPublishedLocus) {
  for (const LocusPoint& p : kLocus) {
    const glm::dvec2 xy = sss::planckianLocusXy(p.kelvin);
    EXPECT_NEAR(xy.x, p.x, 1e-3) << p.kelvin << " K";
    EXPECT_NEAR(xy.y, p.y, 1e-3) << p.kelvin << " K";
  }
}

TEST(ColorTemperatureTest, ContinuousAtSplinePieceBoundaries) {
  // The fit switches polynomials at 2222 K (y) and 4000 K (x and y); the pieces must meet.
  for (double k : {2222.0, 4000.0}) {
    const glm::dvec2 below = sss::planckianLocusXy(k - 0.01);
    const glm::dvec2 above = sss::planckianLocusXy(k + 0.01);
    EXPECT_NEAR(below.x, above.x, 1e-3) << k;
    EXPECT_NEAR(below.y, above.y, 1e-3) << k;
  }
}

TEST(ColorTemperatureTest, WarmLightIsRed) {
  const glm::vec3 c = sss::colorTemperatureToLinearRgb(1800.0);
  EXPECT_FLOAT_EQ(c.r, 1.0f);
  EXPECT_GT(c.r, c.g);
  EXPECT_GT(c.g, c.b);
  EXPECT_LT(c.b, 0.2f);  // strongly red: far less blue than red
}

TEST(ColorTemperatureTest, CoolLightIsBlue) {
  const glm::vec3 c = sss::colorTemperatureToLinearRgb(10000.0);
  EXPECT_FLOAT_EQ(c.b, 1.0f);
  EXPECT_GT(c.b, c.r);
}

TEST(ColorTemperatureTest, Near6500KIsNearWhite) {
  const glm::vec3 c = sss::colorTemperatureToLinearRgb(6500.0);
  const float lo = std::min({c.r, c.g, c.b});
  EXPECT_FLOAT_EQ(std::max({c.r, c.g, c.b}), 1.0f);
  EXPECT_GT(lo, 0.9f) << c.r << " " << c.g << " " << c.b;
}

TEST(ColorTemperatureTest, NormalisedAndNonNegativeOverRange) {
  for (double k = 1000.0; k <= 30000.0; k += 250.0) {  // includes the clamped ends
    const glm::vec3 c = sss::colorTemperatureToLinearRgb(k);
    EXPECT_FLOAT_EQ(std::max({c.r, c.g, c.b}), 1.0f) << k;
    EXPECT_GE(std::min({c.r, c.g, c.b}), 0.0f) << k;
  }
}

TEST(ColorTemperatureTest, RejectsNonFinite) {
  EXPECT_THROW(sss::planckianLocusXy(std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
}

}  // namespace
