#include "cubemap_slam/ordered_prefetcher.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace cubemap_slam {
namespace {

TEST(OrderedPrefetcher, HandsOutEveryItemInOrderAndThenNothing) {
  OrderedPrefetcher<int> items(50, [](size_t i) { return static_cast<int>(i * i); }, 3);
  for (int i = 0; i < 50; ++i) {
    const std::optional<int> item = items.next();
    ASSERT_TRUE(item);
    EXPECT_EQ(*item, i * i);
  }
  EXPECT_FALSE(items.next());
  EXPECT_FALSE(items.next());
}

TEST(OrderedPrefetcher, ProducesAtMostDepthAheadOfTheConsumer) {
  std::atomic<size_t> produced{0};
  OrderedPrefetcher<size_t> items(
      20,
      [&](size_t i) {
        ++produced;
        return i;
      },
      2);
  for (size_t taken = 0; taken < 20; ++taken) {
    // However long the consumer waits, the worker stays within two items of it (and the
    // one it may be producing when the limit is checked does not exist: it waits first).
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    EXPECT_LE(produced.load(), taken + 2);
    EXPECT_EQ(*items.next(), taken);
  }
}

TEST(OrderedPrefetcher, StopsWhenDestroyedBeforeTheEnd) {
  std::atomic<size_t> produced{0};
  {
    OrderedPrefetcher<size_t> items(
        1000000,
        [&](size_t i) {
          ++produced;
          return i;
        },
        1);
    EXPECT_EQ(*items.next(), 0u);
  }  // must not produce the remaining items nor hang
  EXPECT_LE(produced.load(), 3u);
}

}  // namespace
}  // namespace cubemap_slam
