// Checking that an oanet::Error names everything it should (the file, the pair, the field, …).
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <initializer_list>
#include <string>

#include "base/error.h"

namespace oanet::test {

// Runs |f|, expects an oanet::Error, and checks that its message contains every one of |parts|.
inline void expect_error_naming(const std::function<void()>& f,
                                std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected oanet::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "message '" << what << "' lacks '" << p << "'";
  }
}

}  // namespace oanet::test
