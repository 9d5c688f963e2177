#include "pipeline/feature_checks.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;

NetworkData roads(ZSource z = ZSource::sample) {
  NetworkData n;
  n.input.name = "roads";
  n.input.z = z;
  n.layer.source = "/data/roads.gpkg";
  n.layer.layer = "roads";
  // fid 1: long; fid 2: 1 m; fid 3: a 1 m piece cut by the domain outline, and a long part.
  n.layer.features.push_back({1, {{{{0, 0, 5}, {10, 0, 6}}}}, {}});
  n.layer.features.push_back({2, {{{{20, 0, 5}, {20, 1, 5}}}}, {}});
  FeaturePart cut{{{30, 0, 5}, {30, 1, 5}}, false, true, false};
  n.layer.features.push_back({3, {cut, {{{40, 0, 5}, {40, 9, 5}}}}, {}});
  return n;
}

TEST(FeatureChecks, LinksShorterThanSnapAreBadFeatures) {
  RulesSection rules;
  rules.snap = 2;
  NetworkData n = roads();
  EXPECT_THROW(
      {
        try {
          check_network_features(n, rules, nullptr);
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("/data/roads.gpkg:roads fid 2: link of length 1 m at (20, 0)"));
          EXPECT_THAT(e.what(), HasSubstr("shorter than rules.snap (2 m)"));
          throw;
        }
      },
      InputError);
  rules.on_bad_feature = "skip";
  n = roads();
  std::vector<std::string> warnings;
  check_network_features(n, rules, &warnings);
  ASSERT_EQ(n.layer.features.size(), 2u);  // fid 2 dropped; fid 3 keeps its cut piece
  EXPECT_EQ(n.layer.features[1].fid, 3);
  EXPECT_EQ(n.layer.features[1].parts.size(), 2u);
  ASSERT_EQ(n.layer.skipped.size(), 1u);
  EXPECT_EQ(n.layer.skipped[0].fid, 2);
  EXPECT_EQ(n.layer.skipped[0].x, 20);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("skipped"));
  const auto items = skipped_features({n});
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].network, "roads");
  EXPECT_EQ(items[0].feature, 2);
}

TEST(FeatureChecks, HeightsFromTheDataOutsideTheOutlierRange) {
  RulesSection rules;
  rules.snap = 0;
  rules.on_bad_feature = "skip";
  NetworkData n = roads(ZSource::geometry);
  n.layer.features[0].parts[0].points[1].z = -32768;
  check_network_features(n, rules, nullptr);
  ASSERT_EQ(n.layer.features.size(), 2u);
  ASSERT_EQ(n.layer.skipped.size(), 1u);
  EXPECT_EQ(n.layer.skipped[0].fid, 1);
  EXPECT_THAT(n.layer.skipped[0].reason,
              HasSubstr("height -32768 at (10, 0) is outside rules.outliers [-11000, 9000]"));
  // Sampled heights are not the data's: not checked here. Nor with outliers: off.
  NetworkData s = roads(ZSource::sample);
  s.layer.features[0].parts[0].points[1].z = -32768;
  check_network_features(s, rules, nullptr);
  EXPECT_EQ(s.layer.features.size(), 3u);
  rules.outliers = false;
  NetworkData g = roads(ZSource::geometry);
  g.layer.features[0].parts[0].points[1].z = -32768;
  check_network_features(g, rules, nullptr);
  EXPECT_EQ(g.layer.features.size(), 3u);
}

}  // namespace
}  // namespace tnm
