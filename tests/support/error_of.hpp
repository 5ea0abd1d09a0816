// SPDX-License-Identifier: MIT
/// @file The message of the geotrack::Error a call throws, for tests that check what an error
/// names (the key, the value).
#pragma once

#include <string>

#include "geotrack/core/error.hpp"

namespace geotrack::test {

/// Runs `f`; returns the message of the Error it throws, or "(no error)" when it returns.
std::string error_of(const auto& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace geotrack::test
