// FixedFifo: order, capacity as a return value, reuse after wrap-around, indexed reads, clear.
#include <gtest/gtest.h>

#include "vigil/core/fixed_fifo.hpp"

namespace vigil {
namespace {

TEST(FixedFifo, KeepsOrderAndRefusesWhenFull) {
  FixedFifo<int, 3> q;
  EXPECT_TRUE(q.empty());
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  EXPECT_TRUE(q.push(3));
  EXPECT_FALSE(q.push(4)) << "full: refused, nothing overwritten";
  EXPECT_EQ(q.size(), 3U);
  int v = 0;
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(q.push(5)) << "room again after a pop, across the wrap-around";
  for (int expect : {2, 3, 5}) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, expect);
  }
  EXPECT_FALSE(q.pop(v));
  EXPECT_TRUE(q.empty());
}

TEST(FixedFifo, IndexReadsOldestFirstAcrossTheWrapAndClearEmpties) {
  FixedFifo<int, 3> q;
  ASSERT_TRUE(q.push(1));
  ASSERT_TRUE(q.push(2));
  int v = 0;
  ASSERT_TRUE(q.pop(v));
  ASSERT_TRUE(q.push(3));
  ASSERT_TRUE(q.push(4));  // stored at the start of the array: the queue wraps
  ASSERT_EQ(q.size(), 3U);
  EXPECT_EQ(q[0], 2);
  EXPECT_EQ(q[1], 3);
  EXPECT_EQ(q[2], 4);
  q.clear();
  EXPECT_TRUE(q.empty());
  EXPECT_FALSE(q.pop(v));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(q.push(10 + i)) << "full capacity again after clear";
  EXPECT_EQ(q[0], 10);
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 10);
}

}  // namespace
}  // namespace vigil
