// Tests lockfree.h: the triple buffer never tears and hands over the newest value; the SPSC queue is FIFO,
// bounded, and loses nothing across threads.
#include "kinhaptics/haptics/lockfree.h"

#include <gtest/gtest.h>

#include <thread>

namespace kinhaptics::haptics {
namespace {

struct Pair {
  long a = 0;
  long b = 0;  // always -a when written
};

TEST(TripleBufferTest, ReaderGetsTheNewestValueOnce) {
  TripleBuffer<int> tb(0);
  int v = -1;
  EXPECT_FALSE(tb.Read(&v));
  EXPECT_EQ(v, 0);
  tb.Write(1);
  tb.Write(2);
  EXPECT_TRUE(tb.Read(&v));
  EXPECT_EQ(v, 2);
  EXPECT_FALSE(tb.Read(&v));
  EXPECT_EQ(v, 2);
}

TEST(TripleBufferTest, ConcurrentReadsNeverTearAndNeverGoBack) {
  TripleBuffer<Pair> tb;
  constexpr long kWrites = 200000;
  std::thread writer([&] {
    for (long i = 1; i <= kWrites; ++i) tb.Write(Pair{i, -i});
  });
  long last = 0;
  Pair p;
  while (last < kWrites) {
    if (tb.Read(&p)) {
      ASSERT_EQ(p.a, -p.b);
      ASSERT_GT(p.a, last);
      last = p.a;
    }
  }
  writer.join();
}

TEST(SpscQueueTest, FifoAndBounded) {
  SpscQueue<int, 4> q;
  EXPECT_EQ(q.capacity(), 3u);
  EXPECT_TRUE(q.Push(1));
  EXPECT_TRUE(q.Push(2));
  EXPECT_TRUE(q.Push(3));
  EXPECT_FALSE(q.Push(4));
  int v = 0;
  EXPECT_TRUE(q.Pop(&v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(q.Push(4));
  for (int expect : {2, 3, 4}) {
    EXPECT_TRUE(q.Pop(&v));
    EXPECT_EQ(v, expect);
  }
  EXPECT_FALSE(q.Pop(&v));
}

TEST(SpscQueueTest, ConcurrentProducerConsumerLoseNothing) {
  SpscQueue<long, 64> q;
  constexpr long kItems = 100000;
  std::thread producer([&] {
    for (long i = 0; i < kItems; ++i) {
      while (!q.Push(i)) std::this_thread::yield();
    }
  });
  long expect = 0, v = 0;
  while (expect < kItems) {
    if (q.Pop(&v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    }
  }
  producer.join();
}

}  // namespace
}  // namespace kinhaptics::haptics
