// Tests of the names users write (core/names.hpp): the nearest of a list for "did you mean", and
// the enum name tables read both ways.
#include "core/names.hpp"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace stemdem {
namespace {

// --- nearest_name ------------------------------------------------------------------------------

TEST(NearestName, SuggestsTheClosestCandidate) {
  const std::vector<std::string> keys = {"diameter", "base_diameter", "top_diameter", "segments"};
  EXPECT_EQ(nearest_name("diameterr", keys), "diameter");
  EXPECT_EQ(nearest_name("diamter", keys), "diameter");
  EXPECT_EQ(nearest_name("top_diametr", keys), "top_diameter");
  EXPECT_EQ(nearest_name("segments", keys), "segments");  // exact
  EXPECT_EQ(nearest_name("colour", keys), "");
  EXPECT_EQ(nearest_name("x", {}), "");
  EXPECT_EQ(nearest_name("", {"abc", "ab"}), "ab");  // 2 edits are always within reach
}

TEST(NearestName, LimitIsMaxOfTwoAndAThirdOfTheLength) {
  // "abcdefghi" has 9 characters: up to 3 edits.
  EXPECT_EQ(nearest_name("abcdefghi", {"abcdefxyz"}), "abcdefxyz");
  EXPECT_EQ(nearest_name("abcdefghi", {"abcdewxyz"}), "");
  // Short words: up to 2 edits.
  EXPECT_EQ(nearest_name("ab", {"xy"}), "xy");
  EXPECT_EQ(nearest_name("abc", {"xyz"}), "");
  // Ties go to the first candidate.
  EXPECT_EQ(nearest_name("ax", {"ay", "az"}), "ay");
}

TEST(NearestName, VeryLongWordsAreNotCompared) {
  const std::string word(100000, 'a');
  EXPECT_EQ(nearest_name(word, {word}), "");
}

// --- Name tables -------------------------------------------------------------------------------

// The values are listed out of the enum's order on purpose: the names come from the pairs.
enum class Colour { Red, Green, Blue };
constexpr std::array<NamedValue<Colour>, 3> kColourNames = {{
    {Colour::Blue, "blue"},
    {Colour::Red, "red"},
    {Colour::Green, "green"},
}};

TEST(NameTable, NamesEveryValueAndReadsEveryNameBack) {
  EXPECT_EQ(name_of(kColourNames, Colour::Red), "red");
  EXPECT_EQ(name_of(kColourNames, Colour::Green), "green");
  EXPECT_EQ(name_of(kColourNames, Colour::Blue), "blue");
  for (const NamedValue<Colour>& entry : kColourNames)
    EXPECT_EQ(value_of(kColourNames, entry.name), entry.value) << entry.name;
  EXPECT_EQ(value_of(kColourNames, "purple"), std::nullopt);
  EXPECT_EQ(value_of(kColourNames, "Red"), std::nullopt);  // names are case-sensitive
}

TEST(NameTable, ListsTheNamesInTheTablesOrder) {
  EXPECT_EQ(names_of(kColourNames), (std::vector<std::string>{"blue", "red", "green"}));
}

TEST(NameTable, AValueMissingFromTheTableIsAProgrammingError) {
  constexpr std::array<NamedValue<Colour>, 1> partial = {{{Colour::Red, "red"}}};
  EXPECT_THROW(name_of(partial, Colour::Blue), std::logic_error);
}

}  // namespace
}  // namespace stemdem
