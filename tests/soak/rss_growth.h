// sss-soak's memory criterion (docs/soak.md): RSS samples after the warm-up, split at the middle
// of the rest of the run, compared half against half in the median and in the peak. A leak
// grows with the work done and lifts the second half's median and its top alike; a heap still
// filling towards its high-water mark lifts only the median, a short stretch of large frames
// only the peak. It fails when both grew past the bound.
#pragma once

#include <algorithm>
#include <vector>

namespace sss::test {

struct RssSample {
  double t;  // seconds since the start of the run
  long kib;
};

struct RssGrowth {
  long medianFirst = 0, medianSecond = 0, peakFirst = 0, peakSecond = 0;
  double median = 0.0, peak = 0.0;  // growth, second half against first (0.05 = 5 %)
  bool comparable = false;          // at least three samples in each half
  bool grew(double bound) const { return comparable && median > bound && peak > bound; }
};

inline RssGrowth rssGrowth(const std::vector<RssSample>& samples, double warmupSeconds) {
  RssGrowth g;
  if (samples.empty()) return g;
  const double middle = (warmupSeconds + samples.back().t) / 2;
  std::vector<long> first, second;
  for (const RssSample& s : samples) {
    if (s.t < warmupSeconds) continue;
    (s.t < middle ? first : second).push_back(s.kib);
  }
  if (first.size() < 3 || second.size() < 3) return g;
  const auto median = [](std::vector<long> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
  };
  g.comparable = true;
  g.medianFirst = median(first);
  g.medianSecond = median(second);
  g.peakFirst = *std::max_element(first.begin(), first.end());
  g.peakSecond = *std::max_element(second.begin(), second.end());
  g.median = double(g.medianSecond - g.medianFirst) / double(g.medianFirst);
  g.peak = double(g.peakSecond - g.peakFirst) / double(g.peakFirst);
  return g;
}

}  // namespace sss::test
