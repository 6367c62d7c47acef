// Tests of the calibration parameters (calibration/parameters.hpp): `--fix NAME=VALUE` values in
// SI units or with a unit suffix, converted exactly (12.5MPa is the double nearest 1.25e7, as
// the literal 12.5e6 is), and refused outside each parameter's range or when not a number, with
// a message that quotes the user's option and says what to write.
#include "calibration/parameters.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;

std::string fix_error(const std::string& item) {
  try {
    parse_fixed_parameter(item);
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--fix") << item;
    return e.what();
  }
  ADD_FAILURE() << item << " was accepted";
  return {};
}

TEST(FixedParameter, SiValuesAndUnitSuffixesGiveTheSameDoubleAsTheSiLiteral) {
  using P = std::pair<Param, double>;
  EXPECT_EQ(parse_fixed_parameter("youngs_modulus=12e9"), (P{Param::YoungsModulus, 12e9}));
  EXPECT_EQ(parse_fixed_parameter("youngs_modulus=12GPa"), (P{Param::YoungsModulus, 12e9}));
  EXPECT_EQ(parse_fixed_parameter("youngs_modulus=12.3 GPa"), (P{Param::YoungsModulus, 12.3e9}));
  EXPECT_EQ(parse_fixed_parameter("youngs_modulus=12300MPa"), (P{Param::YoungsModulus, 12.3e9}));
  EXPECT_EQ(parse_fixed_parameter("modulus_of_rupture=25MPa"), (P{Param::ModulusOfRupture, 25e6}));
  EXPECT_EQ(parse_fixed_parameter("elastic_limit=30.7MPa"), (P{Param::ElasticLimit, 30.7e6}));
  EXPECT_EQ(parse_fixed_parameter("elastic_limit=30700kPa"), (P{Param::ElasticLimit, 30.7e6}));
  EXPECT_EQ(parse_fixed_parameter("elastic_limit=3.07e7Pa"), (P{Param::ElasticLimit, 30.7e6}));
  EXPECT_EQ(parse_fixed_parameter("elastic_limit=3.07e1MPa"), (P{Param::ElasticLimit, 30.7e6}));
  EXPECT_EQ(parse_fixed_parameter("contact_stiffness=50MN/m"), (P{Param::ContactStiffness, 5e7}));
  EXPECT_EQ(parse_fixed_parameter("contact_stiffness=50kN/mm"), (P{Param::ContactStiffness, 5e7}));
  EXPECT_EQ(parse_fixed_parameter("contact_stiffness=5e7"), (P{Param::ContactStiffness, 5e7}));
  EXPECT_EQ(parse_fixed_parameter("alpha_unld=1.2"), (P{Param::AlphaUnld, 1.2}));
  EXPECT_EQ(parse_fixed_parameter("alpha_nl=0"), (P{Param::AlphaNl, 0.0}));
  EXPECT_EQ(parse_fixed_parameter("damping_ratio=+0.05"), (P{Param::DampingRatio, 0.05}));
}

// Issue 16 §4: youngs_modulus=12 is 12 Pa, a value meant in GPa.
TEST(FixedParameter, AValueOutsideItsRangeIsRefusedWithTheOptionTheRangeAndTheUnitHint) {
  const std::string e = fix_error("youngs_modulus=12");
  EXPECT_THAT(e, HasSubstr("got '--fix youngs_modulus=12', that is 12 Pa, expected youngs_modulus (MOE) in "
                           "[0.1, 100] GPa; a value without a unit is in Pa: for 12 GPa write "
                           "--fix youngs_modulus=12GPa"));
  EXPECT_THAT(fix_error("modulus_of_rupture=52"),
              HasSubstr("for 52 MPa write --fix modulus_of_rupture=52MPa"));
  EXPECT_THAT(fix_error("youngs_modulus=12MPa"),
              HasSubstr("that is 12000000 Pa, expected youngs_modulus (MOE) in [0.1, 100] GPa (check the unit"));
  EXPECT_THAT(fix_error("youngs_modulus=-12GPa"), HasSubstr("in [0.1, 100] GPa"));
  EXPECT_THAT(fix_error("alpha_nl=1"), HasSubstr("got '--fix alpha_nl=1', expected alpha_nl (alpha_NL) in [0, 1)"));
  EXPECT_THAT(fix_error("alpha_unld=0"), HasSubstr("expected alpha_unld (alpha_Unld) > 0"));
  EXPECT_THAT(fix_error("contact_restitution=0"), HasSubstr("in (0, 1]"));
  EXPECT_THAT(fix_error("damping_ratio=1.5"), HasSubstr("in [0, 1]"));
  EXPECT_THAT(fix_error("contact_stiffness=50"), HasSubstr("that is 50 N/m, expected contact_stiffness "
                                                           "(k_contact) in [0.001, 1e+06] MN/m"));
}

TEST(FixedParameter, UnknownUnitsAndNonNumbersAreRefusedClearly) {
  EXPECT_THAT(fix_error("youngs_modulus=12gpa"),
              HasSubstr("got '--fix youngs_modulus=12gpa' with the unit 'gpa', expected one of the units "
                        "Pa, kPa, MPa, GPa of youngs_modulus (for example --fix youngs_modulus=12GPa) "
                        "(units are case-sensitive: did you mean 'GPa'?)"));
  EXPECT_THAT(fix_error("youngs_modulus=12psi"), HasSubstr("with the unit 'psi', expected one of the units"));
  EXPECT_THAT(fix_error("alpha_unld=1.2GPa"),
              HasSubstr("expected a number without a unit: alpha_unld is dimensionless"));
  for (const char* item : {"alpha_unld=abc", "alpha_unld=nan", "alpha_unld=inf", "alpha_unld=1.2.3",
                           "youngs_modulus=GPa", "youngs_modulus=1,2GPa"}) {
    EXPECT_THAT(fix_error(item), HasSubstr("is not a finite number, expected NAME=VALUE with VALUE a number"))
        << item;
  }
  EXPECT_THAT(fix_error("youngs_modulus=abc"),
              HasSubstr("'abc' is not a finite number, expected NAME=VALUE with VALUE a number in Pa or "
                        "with a unit: Pa, kPa, MPa, GPa (for example --fix youngs_modulus=12GPa)"));
  EXPECT_THAT(fix_error("youngs_modulus"), HasSubstr("got '--fix youngs_modulus', expected NAME=VALUE"));
  EXPECT_THAT(fix_error("youngs_modulus="), HasSubstr("got '--fix youngs_modulus=', expected NAME=VALUE"));
  EXPECT_THAT(fix_error("youngs_modulos=12GPa"), HasSubstr("did you mean 'youngs_modulus'?"));
  EXPECT_LT(fix_error("alpha_unld=" + std::string(1000, '9') + "x").size(), 400u) << "the item is shortened";
}

}  // namespace
}  // namespace stemdem
