#pragma once
// Errors raised while loading inputs (config, artifacts, command lines). Never used on the
// real-time path, which returns numeric codes instead.
#include <stdexcept>
#include <string>

namespace stickslip {

// A bad input value: `where` names the key or file position, `why` says what is wrong.
class InputError : public std::runtime_error {
 public:
  InputError(std::string where, const std::string& why)
      : std::runtime_error(where + ": " + why), where_(std::move(where)) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

// A well the config reader accepts but commissioning cannot reduce, for a stated physical cause
// (no stable steady state below the drive's top speed): the well is right, it has no model.
// `stickslip` exits with kRefusedWellStatus on it, so that `stickslip up` can tell it from a
// mistake in the file (InputError, status 2).
class RefusedWell : public InputError {
 public:
  using InputError::InputError;
};
inline constexpr int kRefusedWellStatus = 3;

}  // namespace stickslip
