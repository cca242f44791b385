// The fit-file reader (export/fitted_model.h) on the files its fuzz target (fuzz/fitjson_fuzz.cc)
// found it mishandling: each is refused with anisofit's Error and a short message, where it
// threw another exception, read past the end of a list, or echoed the input whole.
#include <gtest/gtest.h>

#include <exception>
#include <string>

#include "export/fitted_model.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::fresh_dir;
using testing::write_text;

// What reading `text` as a fit file does: "ok", the Error's message, or "other exception: ...".
std::string outcome(const std::string& text) {
  const auto dir = fresh_dir("fitted");
  write_text(dir / "f.json", text);
  try {
    (void)read_fitted_model((dir / "f.json").string());
    return "ok";
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other exception: ") + e.what();
  }
}

void expect_refused(const std::string& text, const std::string& words) {
  const std::string got = outcome(text);
  EXPECT_NE(got.find(words), std::string::npos) << got.substr(0, 300);
  EXPECT_LE(got.size(), 400u) << got.substr(0, 300);
}

// A number beyond the doubles: nlohmann throws out_of_range, not parse_error (before, the
// command line said "internal error", status 3).
TEST(FittedModel, ANumberBeyondTheDoublesIsRefused) {
  expect_refused(R"({"model": "takagi", "params": {"a": 1e999}})",
                 "holds a number too large for a double");
}

// Per-channel lists of different lengths (before, the shorter was read past its end), and a
// list for a parameter that takes one number (before, its last value was kept).
TEST(FittedModel, ListsAreOfOneLengthAndOnlyPerChannel) {
  expect_refused(R"({"model": "takagi", "params": {"ks": [0.9, 0.8, 0.7], "kd": [0.1]}})",
                 "params.ks has 3 values and params.kd 1");
  expect_refused(R"({"model": "takagi", "params": {"a": [0.1, 0.2, 0.3]}})",
                 "params.a is a list, but a has one value for every channel");
  EXPECT_EQ(outcome(R"({"model": "takagi", "params": {"a": 0.1, "b": 0.3, "c": 1, "psi": 0,
                        "ks": [0.9, 0.8, 0.7], "kd": [0, 0, 0]}})"),
            "ok");
}

// The selected candidate of a report that is not an object, or whose label is not text
// (before, nlohmann's type_error).
TEST(FittedModel, TheSelectedCandidateIsAnObject) {
  expect_refused(R"({"selected_index": 0, "models": [3]})", "is not an object");
  EXPECT_EQ(outcome(R"({"selected_index": 0, "models": [{"label": 7, "model": "lambert",
                        "params": {"kd": 0.5}}]})"),
            "ok");
}

// Text of the file in a message is an excerpt: an unknown parameter's or model's name, and
// the token a JSON error last read (before, each was echoed whole: here 100,000 bytes).
TEST(FittedModel, MessagesQuoteTheFileShort) {
  const std::string big(100000, 'x');
  expect_refused(R"({"model": "takagi", "params": {")" + big + R"(": 1}})",
                 "unknown parameter 'xxx");
  expect_refused(R"({"model": ")" + big + R"(", "params": {}})", "unknown model 'xxx");
  expect_refused(R"({"model": ")" + big, "is not JSON");
  expect_refused(R"({"model": ")" + big, " bytes)");
}

}  // namespace
}  // namespace anisofit
