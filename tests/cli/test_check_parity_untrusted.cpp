// Issue #12, "Why" 10: a parity fixture is input. An Inf published error (a tolerance of Inf)
// made every group "pass"; NaN inputs made groups FAIL with exit 1 as if the model were wrong.
// Both are a bad file: exit 3 naming the file and the value. Copies of the shipped tiny fixture
// are crafted with the HDF5 C API.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
#include "tests/support/hdf5_craft.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

class UntrustedFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::copy_file(test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), path_);
  }
  void expect_bad_input(const std::string& names) {
    const test::CliResult r = test::run_cli("check-parity " + path_);
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find(path_), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("pass"), std::string::npos) << r.output;
  }
  test::TempPath file_{".h5"};
  const std::string path_ = file_.str();
};

TEST_F(UntrustedFixture, AnInfinitePublishedErrorIsRejected) {
  test::set_double_attribute(path_, "float32_error_of_reference_code", "eval/logits", INFINITY);
  expect_bad_input("'eval/logits'");
}

TEST_F(UntrustedFixture, ANegativePublishedErrorIsRejected) {
  test::set_double_attribute(path_, "float32_error_of_reference_code", "eval/e_hat", -1e-6);
  expect_bad_input("'eval/e_hat'");
}

TEST_F(UntrustedFixture, NanInputsAreBadInputNotAFailure) {
  test::set_dataset_element(path_, "inputs/xs", 5, NAN);
  expect_bad_input("'inputs/xs' element 5");
}

TEST_F(UntrustedFixture, NanReferenceAnswersAreBadInput) {
  test::set_dataset_element(path_, "eval/logits_0", 0, NAN);
  expect_bad_input("'eval/logits_0' element 0");
}

}  // namespace
}  // namespace oanet
