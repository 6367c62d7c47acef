// Tests of campaign/mpi.hpp that need no mpirun: whether the build has MPI, and that a build
// without it says so instead of running. The transport itself runs across real ranks in
// tests/mpi_dispatch_check.cpp (MpiDispatch.* tests, MPI builds only).
#include "campaign/mpi.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

namespace stemdem {
namespace {

#ifdef STEMDEM_HAVE_MPI
TEST(Mpi, TheBuildSaysItHasMpi) { EXPECT_TRUE(mpi_built()); }
#else
TEST(Mpi, ABuildWithoutMpiSaysSoAndThrows) {
  EXPECT_FALSE(mpi_built());
  try {
    MpiSession session;
    FAIL() << "expected MpiSession to throw in a build without MPI";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("built without MPI"));
  }
}
#endif

}  // namespace
}  // namespace stemdem
