#pragma once
// The error every layer throws for bad user input (a file, row, field or value a user can
// correct): one class in a neutral place, so that the host harness, the fitting layer and the
// readers do not borrow the physics layer's type, and the command line and the Python module
// catch one type (exit status 2, ValueError). The message is complete: it names the file, row
// or parameter, the value and what is allowed. Standard library only.
#include <stdexcept>
#include <string>

namespace brdf {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace brdf
