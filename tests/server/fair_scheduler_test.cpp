#include "fair_scheduler.h"

#include <string>

#include <gtest/gtest.h>

using sss::server::FairScheduler;

TEST(FairScheduler, LatestWinsPerKey) {
  FairScheduler<std::string> s;
  EXPECT_FALSE(s.submit(1, "a"));
  auto replaced = s.submit(1, "b");
  ASSERT_TRUE(replaced);
  EXPECT_EQ(*replaced, "a");
  EXPECT_EQ(s.pendingCount(), 1u);
  auto job = s.next();
  ASSERT_TRUE(job);
  EXPECT_EQ(job->first, 1u);
  EXPECT_EQ(job->second, "b");
  EXPECT_FALSE(s.next());
}

TEST(FairScheduler, BurstOfFiftyIsOneJob) {
  FairScheduler<int> s;
  for (int i = 0; i < 50; ++i) s.submit(7, i);
  EXPECT_EQ(s.pendingCount(), 1u);
  auto job = s.next();
  ASSERT_TRUE(job);
  EXPECT_EQ(job->second, 49);
}

TEST(FairScheduler, RoundRobinAcrossKeys) {
  FairScheduler<int> s;
  s.submit(1, 10);
  s.submit(2, 20);
  s.submit(3, 30);
  auto a = s.next();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->first, 1u);
  s.finish(1);
  s.submit(1, 11);  // key 1 comes back: it goes behind 2 and 3
  EXPECT_EQ(s.next()->first, 2u);
  EXPECT_EQ(s.next()->first, 3u);
  EXPECT_EQ(s.next()->first, 1u);
}

TEST(FairScheduler, ChattyClientCannotStarveOthers) {
  FairScheduler<int> s;
  s.submit(1, 0);
  s.submit(2, 0);
  // Key 1 resubmits many times while queued: it keeps ONE place in line.
  for (int i = 0; i < 100; ++i) s.submit(1, i);
  EXPECT_EQ(s.next()->first, 1u);
  EXPECT_EQ(s.next()->first, 2u);
}

TEST(FairScheduler, BusyKeyIsSkippedUntilFinished) {
  FairScheduler<int> s;
  s.submit(1, 1);
  auto first = s.next();
  ASSERT_TRUE(first);
  EXPECT_TRUE(s.isBusy(1));
  s.submit(1, 2);  // a new frame while the previous is being encoded
  s.submit(2, 3);
  auto second = s.next();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->first, 2u);  // 1 is busy: 2 goes first
  EXPECT_FALSE(s.next());
  EXPECT_FALSE(s.hasRunnable());
  s.finish(1);
  EXPECT_TRUE(s.hasRunnable());
  auto third = s.next();
  ASSERT_TRUE(third);
  EXPECT_EQ(third->first, 1u);
  EXPECT_EQ(third->second, 2);
}

TEST(FairScheduler, RemoveDropsPendingAndIdleTracksBusy) {
  FairScheduler<int> s;
  s.submit(1, 1);
  s.submit(2, 2);
  auto removed = s.remove(1);
  ASSERT_TRUE(removed);
  EXPECT_EQ(*removed, 1);
  EXPECT_FALSE(s.remove(1));
  auto job = s.next();
  ASSERT_TRUE(job);
  EXPECT_EQ(job->first, 2u);
  EXPECT_FALSE(s.idle());  // 2 is still busy (encoding)
  s.finish(2);
  EXPECT_TRUE(s.idle());
}
