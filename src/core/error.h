#pragma once

#include <stdexcept>
#include <string>

namespace morphotex {

/// Base of every failure a user can cause. Messages are one line and name the
/// file, vertex, face or feature at fault.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// The input is malformed: a bad mesh, feature, parameter or scene field.
class InputError : public Error {
public:
  using Error::Error;
};

/// A file could not be read or written.
class IoError : public Error {
public:
  using Error::Error;
};

/// A numerical step failed (for example a factorisation that is not positive definite).
class SolverError : public Error {
public:
  using Error::Error;
};

} // namespace morphotex
