// The validation suite (src/validation/cases.cpp), one test per group: every case must be within
// its tolerance of the independent reference (beam theory, exact expectations, conservation).
#include "validation/cases.hpp"

#include <gtest/gtest.h>

namespace stemdem {
namespace {

class ValidationGroup : public ::testing::TestWithParam<std::string> {};

TEST_P(ValidationGroup, EveryCaseWithinTolerance) {
  const std::vector<ValidationCase> cases = run_validation_group(GetParam());
  ASSERT_FALSE(cases.empty());
  for (const ValidationCase& c : cases) {
    EXPECT_TRUE(c.passed) << c.name << ": model " << c.model << ", reference " << c.reference
                          << ", rel. error " << c.rel_error << " > tolerance " << c.tolerance
                          << " (" << c.note << ")";
    EXPECT_GE(c.tolerance, 0.0) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Suite, ValidationGroup, ::testing::ValuesIn(validation_case_groups()),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace stemdem
