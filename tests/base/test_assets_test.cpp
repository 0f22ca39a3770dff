// The data-test rule of tests/common/test_assets.h: only a *DataTest suite may ask for
// ../shared/data, and with VIAFACE_REQUIRE_ASSETS=1 a missing data folder fails the test.
#include "test_assets.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <string>

#include "scoped_env.h"

namespace viaface::testing {
namespace {

// What a data test does first (EXPECT_FATAL_FAILURE takes a statement without local variables).
void AskForTheData() {
  VIAFACE_REQUIRE_ASSETS(assets);
  (void)assets;
}

TEST(TestAssets, ATestOutsideADataTestSuiteThatAsksForTheDataFails) {
  const ScopedEnv assets("VIAFACE_ASSETS", "/");  // a folder, so only the suite's name is at fault
  EXPECT_FATAL_FAILURE(AskForTheData(), "suite 'TestAssets' reads ../shared/data, so its name must end in DataTest");
}

TEST(TestAssets, RequiringTheDataIsOnWhenTheVariableIsSetAndNotZero) {
  {
    const ScopedEnv unset("VIAFACE_REQUIRE_ASSETS", nullptr);
    EXPECT_FALSE(AssetsRequired());
  }
  const ScopedEnv zero("VIAFACE_REQUIRE_ASSETS", "0");
  EXPECT_FALSE(AssetsRequired());
  const ScopedEnv one("VIAFACE_REQUIRE_ASSETS", "1");
  EXPECT_TRUE(AssetsRequired());
}

// Named *DataTest as the rule asks, though it needs no data: it checks the failure without it.
TEST(TestAssetsDataTest, AMissingDataFolderFailsWhenTheDataIsRequired) {
  const ScopedEnv assets("VIAFACE_ASSETS", "/nonexistent/shared/data");
  const ScopedEnv required("VIAFACE_REQUIRE_ASSETS", "1");
  EXPECT_FATAL_FAILURE(AskForTheData(), "VIAFACE_REQUIRE_ASSETS is set, but VIAFACE_ASSETS is not the ../shared/data folder");
}

}  // namespace
}  // namespace viaface::testing
