#include "viaface/base/json_reading.h"

#include <gtest/gtest.h>

#include <fstream>

#include "scratch_folder.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

InputError ErrorOf(std::string_view text) {
  try {
    ParseJson(text, "f.json");
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError for " << text;
  return InputError("", "", "");
}

TEST(ParseJson, ValidTextParses) {
  EXPECT_EQ(ParseJson(R"({"a": [1, 2.5, "x"]})", "f.json")["a"][1].get<double>(), 2.5);
}

TEST(ParseJson, ASyntaxErrorNamesTheFileLineAndColumn) {
  const InputError error = ErrorOf("{\n  \"a\": 1,\n  \"b\" 2\n}");
  EXPECT_EQ(error.file(), "f.json");
  EXPECT_EQ(error.place(), "line 3, column 7");
  EXPECT_NE(error.cause().find("not valid JSON"), std::string::npos) << error.cause();
}

TEST(ParseJson, TextCutShortIsAnErrorAtItsEnd) {
  EXPECT_EQ(ErrorOf("{\"a\": ").place(), "line 1, column 7");
  EXPECT_EQ(ErrorOf("").place(), "line 1, column 1");
}

// nlohmann/json throws out_of_range, not parse_error, for a number past a double's range; the
// labels reader once let it escape (found by labels_json_fuzz).
TEST(ParseJson, ANumberTooLargeForADoubleIsAnInputError) {
  const InputError error = ErrorOf("{\"a\": 5555555555e555}");
  EXPECT_EQ(error.file(), "f.json");
  EXPECT_NE(error.cause().find("not valid JSON"), std::string::npos) << error.cause();
}

TEST(ReadJsonFile, AMissingFileIsNamed) {
  testing::ScratchFolder dir("json");
  std::ofstream(dir / "ok.json") << "[true]";
  EXPECT_TRUE(ReadJsonFile(dir / "ok.json")[0].get<bool>());
  try {
    ReadJsonFile(dir / "absent.json");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), (dir / "absent.json").string());
    EXPECT_EQ(error.cause(), "no such file");
  }
}

}  // namespace
}  // namespace viaface::base
