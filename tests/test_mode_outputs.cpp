// The files of a modal analysis (io/mode_outputs.hpp): the CSV tables of a ModalResult built by
// hand (so every cell is known), and the ParaView series written for a compiled scenario.
#include "io/mode_outputs.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "test_support.hpp"
#include "validation/cases.hpp"

namespace stemdem {
namespace {

using ::testing::HasSubstr;

// Two modes of a one-bond stem (2 nodes).
ModalResult two_modes() {
  ModalResult r;
  Mode a;
  a.frequency = 2.0;
  a.period = 0.5;
  a.motion = ModeMotion::Twist;
  a.shares = {0.0, 0.25, 0.0, 0.75};
  a.shape = Eigen::VectorXd::Zero(12);
  a.shape[9] = 1.0;
  Mode b;
  b.frequency = 0.0;
  b.period = std::numeric_limits<double>::infinity();
  b.motion = ModeMotion::Axial;
  b.shares = {1.0, 0.0, 0.0, 0.0};
  b.shape = Eigen::VectorXd::Zero(12);
  b.shape[0] = b.shape[6] = 1.0;
  r.modes = {a, b};
  return r;
}

CompiledScenario one_bond() {
  return compile(beam_scenario(validation_wood(), straight_stem("s", 0.1, 0.08, 1), 1.0));
}

TEST(ModeOutputs, ModesCsvHasOneRowPerModeWithItsShares) {
  EXPECT_EQ(modes_csv(two_modes()),
            "mode,frequency_hz,period_s,motion,axial_share,bending_vertical_share,"
            "bending_horizontal_share,twist_share\n"
            "1,2,0.5,twist,0,0.25,0,0.75\n"
            "2,0,inf,axial,1,0,0,0\n");
}

TEST(ModeOutputs, ModeShapesCsvHasOneRowPerModeAndNode) {
  const CompiledScenario sc = one_bond();
  EXPECT_EQ(mode_shapes_csv(sc.model, two_modes()),
            "mode,node,stem,dx,dy,dz,rx,ry,rz\n"
            "1,0,s,0,0,0,0,0,0\n"
            "1,1,s,0,0,0,1,0,0\n"
            "2,0,s,1,0,0,0,0,0\n"
            "2,1,s,1,0,0,0,0,0\n");
}

TEST(ModeOutputs, WritesTheTablesAndOneVtpPerModeListedInThePvd) {
  const test::TempDir dir;
  const CompiledScenario sc = one_bond();
  const std::vector<std::string> written = write_modal_outputs(dir.path().string(), sc, two_modes());
  EXPECT_EQ(written, (std::vector<std::string>{"modes.csv", "mode_shapes.csv", "paraview/modes.pvd"}));
  const std::string pvd = test::read_text(dir.path() / "paraview" / "modes.pvd");
  EXPECT_THAT(pvd, HasSubstr("timestep=\"1\" group=\"\" part=\"0\" file=\"modes_001.vtp\""));
  EXPECT_THAT(pvd, HasSubstr("timestep=\"2\" group=\"\" part=\"0\" file=\"modes_002.vtp\""));
  for (const char* file : {"modes_001.vtp", "modes_002.vtp"}) {
    const std::string vtp = test::read_text(dir.path() / "paraview" / file);
    EXPECT_THAT(vtp, HasSubstr("Name=\"mode_shape\" NumberOfComponents=\"3\""));
    EXPECT_THAT(vtp, HasSubstr("Name=\"mode_rotation\" NumberOfComponents=\"3\""));
    EXPECT_THAT(vtp, HasSubstr("NumberOfPoints=\"2\""));
  }
}

}  // namespace
}  // namespace stemdem
