#pragma once
// Image equality for the tests, Filament-style: a failed comparison says how many pixels
// differ and by how much and, with DEEPIMAGE_TEST_IMAGES=folder, leaves the expected, actual
// and difference images there (named after the test) to look at.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <string>

#include "util/ImageCompare.h"

namespace deepimage::test {

// Success when actual has every pixel of expected to the bit; use as
// EXPECT_TRUE(sameImage(expected, actual)).
inline ::testing::AssertionResult sameImage(const Image& expected, const Image& actual,
                                            const std::string& what = "image") {
  const util::PixelAgreement a = util::pixelAgreement(expected, actual, 0.0f);
  if (a.pixels && a.identical == a.pixels && expected.width == actual.width)
    return ::testing::AssertionSuccess();
  ::testing::AssertionResult failure = ::testing::AssertionFailure();
  if (!a.pixels)
    failure << what << ": sizes differ (" << expected.width << "x" << expected.height << " and "
            << actual.width << "x" << actual.height << ")";
  else
    failure << what << ": " << (a.pixels - a.identical) << " of " << a.pixels
            << " pixels differ, by at most " << a.maxDifference;
  const std::filesystem::path folder = util::failureImageFolder();
  if (!folder.empty()) {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "image";
    name += "." + what;
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
    for (const std::filesystem::path& p :
         util::writeComparisonImages(folder, name, expected, actual))
      failure << "\n  wrote " << p.string();
  }
  return failure;
}

}  // namespace deepimage::test
