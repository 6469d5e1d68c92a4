#pragma once

// What bad input says: the one line an io::InputError carries, for tests of the messages.

#include <functional>
#include <string>

#include "io/input_error.hpp"

namespace coopmanip::test {

/// The InputError `f` throws, as its one line; "(no error)" when it throws none.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace coopmanip::test
