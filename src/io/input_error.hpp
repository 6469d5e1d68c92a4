#pragma once

#include <stdexcept>
#include <string>

namespace coopmanip::io {

/// Bad user input (a file, a command-line value): what() is one line, "SOURCE:LINE: FIELD: expected ..., got
/// ...".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& source, int line, const std::string& field, const std::string& problem);

  const std::string& field() const noexcept { return field_; }
  /// What was wrong, without the source and the field ("expected ..., got ...").
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string field_, problem_;
};

}  // namespace coopmanip::io
