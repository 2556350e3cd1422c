#pragma once
#include <stdexcept>
#include <string>

namespace ncp {
// Every error ncp reports to a user: the message names the file, line, key or option at fault.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
}  // namespace ncp
