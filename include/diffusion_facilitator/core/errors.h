// Typed exceptions of the computing core. Every message says what was wrong and, where it helps, what to do.
#pragma once

#include <stdexcept>
#include <string>

namespace diffusion_facilitator {

// Base of every error the core throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration value is missing, of the wrong type or out of its allowed values.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A file is missing, unreadable, truncated or not in the expected format.
class FormatError : public Error {
 public:
  using Error::Error;
};

// An input of the wrong size, type or content (an image, a tensor, a keypoint vector).
class InputError : public Error {
 public:
  using Error::Error;
};

}  // namespace diffusion_facilitator
