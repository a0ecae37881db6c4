#pragma once
// The one error hierarchy of travex (STYLE.md §5). Exceptions are for bad input or configuration
// at a boundary; their message names the file or parameter and what is wrong. The CLI maps
// InvalidInput and InvalidConfig to exit code 2 and anything else to exit code 1.

#include <stdexcept>
#include <string>

namespace travex {

/// Base of every travex exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file, cloud, world or instance that cannot be used (missing, corrupt, out of range).
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A parameter, flag or option with an unknown name or an out-of-range value.
class InvalidConfig : public Error {
 public:
  using Error::Error;
};

/// A planner found no feasible answer (unreachable goal, empty instance).
class PlanningFailed : public Error {
 public:
  using Error::Error;
};

/// A numerical routine failed beyond its own recovery (e.g. Cholesky after jitter).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace travex
