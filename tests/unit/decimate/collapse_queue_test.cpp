#include "decimate/collapse_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "support/synthetic.hpp"

namespace tnm {
namespace {

// Random sets, updates and removals against a sorted reference: the queue pops in
// (err, len2, id) order whatever the history of a key.
TEST(CollapseQueue, PopsInKeyOrderAfterRandomUpdates) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    test::Rng rng(seed);
    const std::size_t n = 500;
    CollapseQueue q;
    q.reset(n);
    std::vector<std::tuple<double, double, VertexId>> ref(n, {-1, 0, 0});
    for (int step = 0; step < 5000; ++step) {
      const auto v = static_cast<VertexId>(rng.next() % n);
      if (rng.uniform() < 0.2) {
        q.remove(v);
        ref[v] = {-1, 0, v};
      } else {
        // Coarse keys so that ties in err and len2 are common.
        const double e = static_cast<double>(rng.next() % 8), l = static_cast<double>(rng.next() % 3);
        q.set(v, e, l);
        ref[v] = {e, l, v};
      }
    }
    std::vector<std::tuple<double, double, VertexId>> expect;
    for (const auto& r : ref)
      if (std::get<0>(r) >= 0) expect.push_back(r);
    std::sort(expect.begin(), expect.end());
    ASSERT_EQ(q.size(), expect.size());
    for (const auto& e : expect) {
      ASSERT_FALSE(q.empty());
      EXPECT_EQ(q.top(), std::get<2>(e));
      EXPECT_EQ(q.top_entry().err, std::get<0>(e));
      q.remove(q.top());
    }
    EXPECT_TRUE(q.empty());
  }
}

TEST(CollapseQueue, HeapifyMatchesIncrementalInsertion) {
  test::Rng rng(9);
  CollapseQueue a, b;
  a.reset(300);
  b.reset(300);
  for (VertexId v = 0; v < 300; ++v) {
    const double e = static_cast<double>(rng.next() % 5), l = rng.uniform();
    a.append(v, e, l);
    b.set(v, e, l);
  }
  a.heapify();
  while (!a.empty()) {
    ASSERT_EQ(a.top(), b.top());
    const VertexId t = a.top();
    a.remove(t);
    b.remove(t);
  }
  EXPECT_TRUE(b.empty());
}

}  // namespace
}  // namespace tnm
