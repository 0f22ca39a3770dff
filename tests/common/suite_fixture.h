// A test suite that holds one fixture object from SetUpTestSuite to TearDownTestSuite: the base
// of the suites over a SmallCorpus (small_corpus.h) or a CliFixture (tests/cli/cli_fixture.h),
// whose heavy part is made once per ctest run (test_fixture.h).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

namespace viaface::testing {

/// F: the fixture type (with Dir(), this process's scratch folder); kMake makes one.
template <class F, std::unique_ptr<F> (*kMake)()>
class SuiteWithFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fixture_ = kMake(); }
  static void TearDownTestSuite() { fixture_.reset(); }
  static const F& Fixture() { return *fixture_; }
  /// This process's scratch folder, for what a test writes (never the fixture's own folder).
  static std::filesystem::path Dir() { return fixture_->Dir(); }

 private:
  inline static std::unique_ptr<F> fixture_;
};

}  // namespace viaface::testing
