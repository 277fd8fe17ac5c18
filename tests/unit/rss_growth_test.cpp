// sss-soak's memory criterion (tests/soak/rss_growth.h) on made-up RSS series: a leak fails it;
// the two shapes that failed earlier criteria without a leak (a heap still filling after the
// warm-up, a short stretch of large frames) pass.
#include <cmath>

#include <gtest/gtest.h>

#include "../soak/rss_growth.h"

namespace sss::test {
namespace {

// Samples every 2 s over 120 s (soak_short's shape) of `kib(t)`, with a swing of +-2 % by the
// mix of frame sizes on top.
template <typename F>
std::vector<RssSample> series(F kib) {
  std::vector<RssSample> s;
  for (int i = 0; i <= 60; ++i) {
    const double t = 2.0 * i;
    s.push_back({t, long(kib(t) * (1.0 + 0.02 * std::sin(t * 1.7)))});
  }
  return s;
}

TEST(RssGrowth, ALeakThatGrowsWithTheWorkFails) {
  // 450 MiB after the warm-up, +25 % by the end: +6-7 % half against half, median and peak.
  const RssGrowth g = rssGrowth(series([](double t) { return 460000.0 * (1.0 + 0.25 * (t - 30.0) / 90.0); }), 30.0);
  ASSERT_TRUE(g.comparable);
  EXPECT_GT(g.median, 0.05);
  EXPECT_GT(g.peak, 0.05);
  EXPECT_TRUE(g.grew(0.05));
}

TEST(RssGrowth, AHeapReachingItsHighWaterMarkLatePasses) {
  // 454 MiB after the warm-up until, late in the first half, a mix of the largest frames lifts
  // the heap's high-water mark to 494 MiB, where it stays: the first half's median sits below
  // the second's, the peaks are equal (2026-12-22's soak_short with interactive frames at 0.5).
  const RssGrowth g = rssGrowth(series([](double t) { return t < 66.0 ? 454.0 * 1024 : 494.0 * 1024; }), 30.0);
  ASSERT_TRUE(g.comparable);
  EXPECT_GT(g.median, 0.05) << "the shape the median alone failed";
  EXPECT_LT(g.peak, 0.05);
  EXPECT_FALSE(g.grew(0.05));
}

TEST(RssGrowth, AShortStretchOfLargeFramesPasses) {
  // Flat, but four samples of the second half 10 % up (several sessions at the largest size).
  const RssGrowth g = rssGrowth(series([](double t) { return t > 96.0 && t < 104.0 ? 506000.0 : 460000.0; }), 30.0);
  ASSERT_TRUE(g.comparable);
  EXPECT_GT(g.peak, 0.05) << "the shape the peak alone failed";
  EXPECT_LT(g.median, 0.01);
  EXPECT_FALSE(g.grew(0.05));
}

TEST(RssGrowth, TooFewSamplesAfterTheWarmUpAreNotComparable) {
  std::vector<RssSample> s = {{0, 1000}, {10, 1000}, {31, 1000}, {32, 1000}, {33, 2000}};
  EXPECT_FALSE(rssGrowth(s, 30.0).comparable);
  EXPECT_FALSE(rssGrowth(s, 30.0).grew(0.05));
  EXPECT_FALSE(rssGrowth({}, 30.0).comparable);
}

}  // namespace
}  // namespace sss::test
