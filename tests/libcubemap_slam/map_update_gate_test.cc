#include "cubemap_slam/map/map_update_gate.h"

#include <gtest/gtest.h>

#include <atomic>
#include <shared_mutex>
#include <thread>
#include <vector>

namespace cubemap_slam {
namespace {

TEST(MapUpdateGate, ReadersShareItAndAWriterWaitsForThemAll) {
  MapUpdateGate gate;
  std::shared_lock<MapUpdateGate> first(gate);
  std::shared_lock<MapUpdateGate> second(gate);  // a second reader gets in at once
  std::atomic<bool> written{false};
  std::thread writer([&] {
    const std::unique_lock<MapUpdateGate> update(gate);
    written = true;
  });
  while (gate.try_lock_shared()) {  // until the writer waits
    gate.unlock_shared();
    std::this_thread::yield();
  }
  first.unlock();
  EXPECT_FALSE(gate.try_lock());  // one reader is still in
  EXPECT_FALSE(written);
  second.unlock();
  writer.join();
  EXPECT_TRUE(written);
}

// A writer waiting keeps new readers out: a tracking loop that takes the gate again at once
// cannot keep a correction waiting.
TEST(MapUpdateGate, AWaitingWriterGoesBeforeANewReader) {
  MapUpdateGate gate;
  std::shared_lock<MapUpdateGate> tracking(gate);
  std::atomic<bool> written{false};
  std::thread writer([&] {
    const std::unique_lock<MapUpdateGate> update(gate);
    written = true;
  });
  // Until the writer waits, a reader still gets in.
  while (gate.try_lock_shared()) {
    gate.unlock_shared();
    std::this_thread::yield();
  }
  EXPECT_FALSE(gate.try_lock());
  std::atomic<bool> written_when_read{false};
  std::thread reader([&] {
    const std::shared_lock<MapUpdateGate> next_frame(gate);
    written_when_read = written.load();
  });
  tracking.unlock();
  writer.join();
  reader.join();
  EXPECT_TRUE(written_when_read);
  EXPECT_TRUE(gate.try_lock());
  gate.unlock();
}

TEST(MapUpdateGate, WritersTakeTurns) {
  MapUpdateGate gate;
  int counter = 0;
  std::vector<std::thread> writers;
  for (int t = 0; t < 4; ++t) {
    writers.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) {
        const std::unique_lock<MapUpdateGate> update(gate);
        ++counter;
      }
    });
  }
  for (std::thread& w : writers) w.join();
  EXPECT_EQ(counter, 4000);
}

}  // namespace
}  // namespace cubemap_slam
