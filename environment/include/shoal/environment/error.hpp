#pragma once
// Every load/convert/validation failure of ocean data is an EnvironmentError
// whose message names the file (and line, field or axis) and the reason.
#include <stdexcept>
#include <string>

namespace shoal::environment {

class EnvironmentError : public std::runtime_error {
 public:
  explicit EnvironmentError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace shoal::environment
