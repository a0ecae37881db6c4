// Yaml: firstRepeatedKey, the check every YAML reader of travex makes.

#include <gtest/gtest.h>

#include "travex/core/Yaml.hpp"

namespace {

using travex::firstRepeatedKey;

TEST(Yaml, AFileWithUniqueKeysHasNoRepeatedKey) {
  EXPECT_FALSE(firstRepeatedKey(YAML::Load("{a: 1, b: {a: 2, c: [ {a: 3}, {a: 4} ]}}")));
  EXPECT_FALSE(firstRepeatedKey(YAML::Load("just a scalar")));
  EXPECT_FALSE(firstRepeatedKey(YAML::Node()));
}

TEST(Yaml, ARepeatedKeyIsNamedByItsPathThroughMapsAndLists) {
  EXPECT_EQ(firstRepeatedKey(YAML::Load("resolution: 0.1\nsize: 3\nresolution: 0.5\n")),
            "resolution");
  EXPECT_EQ(firstRepeatedKey(YAML::Load("robot: {gaits: {fast: 1, fast: 2}}")), "robot.gaits.fast");
  EXPECT_EQ(firstRepeatedKey(YAML::Load("tours: [ {name: a}, {name: b, name: c} ]")),
            "tours[1].name");
  // The first repetition in document order: inside the first key's value before a later key.
  EXPECT_EQ(firstRepeatedKey(YAML::Load("x: {y: 1, y: 2}\nz: 1\nz: 2\n")), "x.y");
}

TEST(Yaml, KeysThatAreListsOrMapsAreLeftToTheReaders) {
  EXPECT_FALSE(firstRepeatedKey(YAML::Load("{[a]: 1, [a]: 2}")));
}

}  // namespace
