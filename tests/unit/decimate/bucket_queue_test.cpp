#include "decimate/bucket_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "support/synthetic.hpp"

namespace tnm {
namespace {

// Random sets (band changes up and down), removals and interleaved pops against a
// sorted reference: the top is always the lowest id of the lowest band.
TEST(BucketQueue, TopIsLowestIdOfLowestBand) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    test::Rng rng(seed);
    const std::size_t n = 700;
    const std::uint32_t bands = 9;
    BucketQueue q;
    q.reset(n, bands);
    std::vector<int> ref(n, -1);
    auto expected_top = [&] {
      std::pair<int, VertexId> best{1 << 30, 0};
      for (VertexId v = 0; v < n; ++v)
        if (ref[v] >= 0) best = std::min(best, std::pair<int, VertexId>{ref[v], v});
      return best.second;
    };
    for (int step = 0; step < 6000; ++step) {
      const auto v = static_cast<VertexId>(rng.next() % n);
      const double r = rng.uniform();
      if (r < 0.15) {
        q.remove(v);
        ref[v] = -1;
      } else if (r < 0.3 && !q.empty()) {
        const VertexId t = q.top();
        ASSERT_EQ(t, expected_top());
        q.remove(t);
        ref[t] = -1;
      } else {
        const auto b = static_cast<std::uint32_t>(rng.next() % bands);
        q.set(v, b);
        ref[v] = static_cast<int>(b);
      }
      ASSERT_EQ(q.contains(v), ref[v] >= 0);
    }
    while (!q.empty()) {
      const VertexId t = q.top();
      ASSERT_EQ(t, expected_top());
      q.remove(t);
      ref[t] = -1;
    }
    EXPECT_TRUE(std::all_of(ref.begin(), ref.end(), [](int b) { return b < 0; }));
  }
}

}  // namespace
}  // namespace tnm
