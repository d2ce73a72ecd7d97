#include "daemon/server/frame_queue.hpp"

#include <gtest/gtest.h>

namespace windlog::daemon::server {
namespace {

SharedFrame frame(std::byte tag) {
  return std::make_shared<const std::vector<std::byte>>(1, tag);
}

std::byte tag_of(const SharedFrame& f) {
  return f->front();
}

TEST(FrameQueue, KeepsOrderAndDropsTheOldestWhenFull) {
  FrameQueue q(3);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(q.push(frame(std::byte(i))));
  EXPECT_TRUE(q.push(frame(std::byte{3})));  // drops 0
  EXPECT_TRUE(q.push(frame(std::byte{4})));  // drops 1
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(tag_of(q.pop()), std::byte{2});
  EXPECT_FALSE(q.push(frame(std::byte{5})));  // room again: nothing dropped
  EXPECT_EQ(tag_of(q.pop()), std::byte{3});
  EXPECT_EQ(tag_of(q.pop()), std::byte{4});
  EXPECT_EQ(tag_of(q.pop()), std::byte{5});
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.pop(), nullptr);
}

TEST(FrameQueue, ReleasesDroppedAndClearedFramesAtOnce) {
  // The queue must not keep a dropped frame's shared buffer alive (it is the group's frame).
  FrameQueue q(1);
  SharedFrame first = frame(std::byte{1});
  q.push(first);
  EXPECT_EQ(first.use_count(), 2);
  q.push(frame(std::byte{2}));
  EXPECT_EQ(first.use_count(), 1);
  SharedFrame second = q.pop();
  q.push(second);
  q.clear();
  EXPECT_EQ(second.use_count(), 1);
  EXPECT_TRUE(q.empty());
}

TEST(FrameQueue, CapacityIsAtLeastOne) {
  FrameQueue q(0);
  EXPECT_EQ(q.capacity(), 1u);
  EXPECT_FALSE(q.push(frame(std::byte{1})));
  EXPECT_TRUE(q.push(frame(std::byte{2})));
  EXPECT_EQ(tag_of(q.pop()), std::byte{2});
}

}  // namespace
}  // namespace windlog::daemon::server
