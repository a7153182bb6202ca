// FixedFifo: order, capacity as a return value, reuse after wrap-around.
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

}  // namespace
}  // namespace vigil
