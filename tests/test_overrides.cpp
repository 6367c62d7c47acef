// Key paths into a scenario document (campaign/overrides.cpp): what a path names, the message
// when it names nothing, and the values set (a vector's length along its direction, integers).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "campaign/overrides.hpp"

namespace {

using ::testing::HasSubstr;
using namespace stemdem;

const char* kDocument = R"(
[materials.spruce]
modulus_of_rupture = 51e6
[[stems]]
name = "log"
diameter = 0.4
segments = 8
[[bodies]]
name = "ground"
shape = "plane"
[[bodies]]
name = "rock"
shape = "sphere"
position = [1, 2, 3]
velocity = [3.0, 0, -4.0]
[[structures]]
name = "fence"
kind = "felled_logs"
spacing = 3.25
log_count = 3
stump_kind = "anchored"
)";

toml::table document() { return toml::parse(kDocument); }

KeyTarget locate(const std::string& path) {
  std::string why;
  const auto t = locate_key(document(), path, &why);
  EXPECT_TRUE(t.has_value()) << path << ": " << why;
  return t.value_or(KeyTarget{});
}

std::string refusal(const std::string& path) {
  std::string why;
  EXPECT_FALSE(locate_key(document(), path, &why).has_value()) << path;
  return why;
}

TEST(LocateKey, NamesTablesEntriesByNameOrIndexAndComponents) {
  EXPECT_EQ(locate("materials.spruce.modulus_of_rupture").kind, KeyKind::Number);
  EXPECT_EQ(locate("stems.log.diameter").kind, KeyKind::Number);
  EXPECT_EQ(locate("stems[0].diameter").kind, KeyKind::Number);
  EXPECT_EQ(locate("bodies.rock.velocity").kind, KeyKind::Vector);
  EXPECT_EQ(locate("bodies.rock.position[2]").kind, KeyKind::Component);
  EXPECT_TRUE(locate("bodies.rock.position[2]").integer) << "the base value 3 is written as an integer";
  EXPECT_EQ(locate("structures.fence.stump_kind").kind, KeyKind::Word);
  const KeyTarget count = locate("structures.fence.log_count");
  EXPECT_EQ(count.kind, KeyKind::Integer);
  EXPECT_TRUE(count.integer);
  const KeyTarget energy = locate("bodies.rock.kinetic_energy");
  EXPECT_EQ(energy.kind, KeyKind::KineticEnergy);
  EXPECT_EQ(energy.body, "rock");
  EXPECT_EQ(energy.velocity_path, "bodies.rock.velocity");
}

TEST(LocateKey, SaysWhatIsMissingAndSuggestsTheNearest) {
  EXPECT_THAT(refusal("materials.spruce.modulus_of_ruptur"), HasSubstr("did you mean 'modulus_of_rupture'?"));
  EXPECT_THAT(refusal("bodies.rokc.velocity"), HasSubstr("no entry named 'rokc' (did you mean 'rock'?)"));
  EXPECT_THAT(refusal("bodies.boulder.velocity"), HasSubstr("its entries: ground, rock"));
  EXPECT_THAT(refusal("stems[3].diameter"), HasSubstr("1 element(s): [3] is past its end"));
  EXPECT_THAT(refusal("bodies.rock.position[3]"), HasSubstr("3 element(s)"));
  EXPECT_THAT(refusal("materials.spruce"), HasSubstr("a table"));
  EXPECT_THAT(refusal("stems.log.diameter.x"), HasSubstr("is a value, not a table"));
  EXPECT_THAT(refusal("bodies.ground.kinetic_energy"), HasSubstr("no key 'kinetic_energy'"))
      << "a body without a velocity has no kinetic energy to set";
  EXPECT_THAT(refusal("a..b"), HasSubstr("not a key path"));
  EXPECT_THAT(refusal("stems[x].diameter"), HasSubstr("not a key path"));
}

TEST(SetKey, SetsNumbersIntegersWordsAndComponents) {
  toml::table doc = document();
  set_key(doc, "materials.spruce.modulus_of_rupture", 40e6);
  set_key(doc, "stems.log.segments", 12.0);
  set_key(doc, "structures.fence.stump_kind", std::string("none"));
  set_key(doc, "bodies.rock.position[2]", 7.5);
  EXPECT_EQ(doc.at_path("materials.spruce.modulus_of_rupture").value<double>(), 40e6);
  EXPECT_TRUE(doc.at_path("stems[0].segments").is_integer());
  EXPECT_EQ(doc.at_path("stems[0].segments").value<std::int64_t>(), 12);
  EXPECT_EQ(doc.at_path("structures[0].stump_kind").value<std::string>(), "none");
  EXPECT_EQ(doc.at_path("bodies[1].position[2]").value<double>(), 7.5)
      << "an integer of the file given a fraction becomes a float";
  EXPECT_TRUE(doc.at_path("bodies[1].position[2]").is_floating_point());
  EXPECT_EQ(doc.at_path("bodies[1].position[0]").value<double>(), 1.0) << "the other components stay";
}

TEST(SetKey, ANumberForAVectorIsItsLengthAlongTheBaseDirection) {
  toml::table doc = document();
  set_key(doc, "bodies.rock.velocity", 10.0);  // the base (3, 0, -4) has length 5
  EXPECT_DOUBLE_EQ(*doc.at_path("bodies[1].velocity[0]").value<double>(), 6.0);
  EXPECT_DOUBLE_EQ(*doc.at_path("bodies[1].velocity[1]").value<double>(), 0.0);
  EXPECT_DOUBLE_EQ(*doc.at_path("bodies[1].velocity[2]").value<double>(), -8.0);
}

TEST(SetKey, RefusesValuesThatDoNotFit) {
  toml::table doc = document();
  set_key(doc, "stems.log.segments", 8.0, /*as_float=*/true);
  EXPECT_TRUE(doc.at_path("stems[0].segments").is_floating_point()) << "as_float: the parser's probe";
  EXPECT_THROW(set_key(doc, "stems.log.diameter", std::string("thick")), std::invalid_argument);
  EXPECT_THROW(set_key(doc, "structures.fence.stump_kind", 1.0), std::invalid_argument);
  toml::table zero = toml::parse("[[bodies]]\nname = \"rock\"\nvelocity = [0, 0, 0]\n");
  try {
    set_key(zero, "bodies.rock.velocity", 3.0);
    FAIL() << "a zero vector has no direction";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("zero vector"));
  }
}

// --- Any node: node_at and put_node (the Python API's scenario[path]) ----------------------

TEST(NodeAt, NamesTablesEntriesAndValues) {
  const toml::table d = document();
  std::string why;
  ASSERT_NE(node_at(d, "materials.spruce", &why), nullptr);
  EXPECT_TRUE(node_at(d, "materials.spruce", &why)->is_table());
  EXPECT_TRUE(node_at(d, "bodies.rock", &why)->is_table());
  EXPECT_TRUE(node_at(d, "bodies.rock.position", &why)->is_array());
  EXPECT_EQ(node_at(d, "bodies.rock.position[2]", &why)->value<double>(), 3.0);
  EXPECT_EQ(node_at(d, "stems[0].segments", &why)->value<std::int64_t>(), 8);
  EXPECT_EQ(node_at(d, "materials.sprice", &why), nullptr);
  EXPECT_THAT(why, HasSubstr("did you mean 'spruce'"));
  EXPECT_EQ(node_at(d, "bodies.rock.kinetic_energy", &why), nullptr);  // derived: no node
  EXPECT_THAT(why, HasSubstr("not a key of the scenario"));
  EXPECT_EQ(node_at(d, "a..b", &why), nullptr);
  EXPECT_THAT(why, HasSubstr("not a key path"));
}

TEST(PutNode, ReplacesAValueAddsAKeyAndSetsAComponent) {
  toml::table d = document();
  std::string why;
  toml::table holder;
  holder.insert("word", "granite");
  holder.insert("vector", toml::array{0.5, 0.0, 1.5});
  holder.insert("number", 2.5e-3);
  ASSERT_TRUE(put_node(d, "bodies.rock.shape", *holder.get("word"), &why)) << why;
  EXPECT_EQ(node_at(d, "bodies.rock.shape", &why)->value<std::string>(), "granite");
  ASSERT_TRUE(put_node(d, "bodies.rock.velocity", *holder.get("vector"), &why)) << why;
  EXPECT_EQ(node_at(d, "bodies.rock.velocity[2]", &why)->value<double>(), 1.5);
  ASSERT_TRUE(put_node(d, "materials.spruce.density", *holder.get("number"), &why)) << why;  // added
  EXPECT_EQ(node_at(d, "materials.spruce.density", &why)->value<double>(), 2.5e-3);
  ASSERT_TRUE(put_node(d, "bodies.rock.position[1]", *holder.get("number"), &why)) << why;
  EXPECT_EQ(node_at(d, "bodies.rock.position[1]", &why)->value<double>(), 2.5e-3);
  EXPECT_EQ(node_at(d, "bodies.rock.position[0]", &why)->value<double>(), 1.0);  // untouched
  // The other entries are left as they were.
  EXPECT_EQ(node_at(d, "bodies.ground.shape", &why)->value<std::string>(), "plane");
}

TEST(PutNode, RefusesAPathWhoseTableOrElementIsNotThere) {
  toml::table d = document();
  std::string why;
  toml::table holder;
  holder.insert("number", 1.0);
  EXPECT_FALSE(put_node(d, "materials.pine.density", *holder.get("number"), &why));
  EXPECT_THAT(why, HasSubstr("'materials' has no key 'pine'"));
  EXPECT_FALSE(put_node(d, "bodies.rock.position[3]", *holder.get("number"), &why));
  EXPECT_THAT(why, HasSubstr("past its end"));
  EXPECT_FALSE(put_node(d, "bodies.rock.shape.x", *holder.get("number"), &why));
  EXPECT_THAT(why, HasSubstr("not under a table"));
  EXPECT_EQ(d, document());  // unchanged by the refusals
}

}  // namespace
