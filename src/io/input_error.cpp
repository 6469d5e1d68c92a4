#include "io/input_error.hpp"

namespace coopmanip::io {

namespace {
std::string compose(const std::string& source, int line, const std::string& field,
                    const std::string& problem) {
  std::string out;
  out.append(source);
  if (line > 0) out.append(":").append(std::to_string(line));
  if (!out.empty()) out.append(": ");
  if (!field.empty()) out.append(field).append(": ");
  out.append(problem);
  return out;
}
}  // namespace

InputError::InputError(const std::string& source, int line, const std::string& field,
                       const std::string& problem)
    : std::runtime_error(compose(source, line, field, problem)), field_(field), problem_(problem) {}

}  // namespace coopmanip::io
