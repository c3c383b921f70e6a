#pragma once

#include <new>
#include <stdexcept>
#include <stop_token>
#include <string>

namespace morphotex {

/// Exit codes of the command line: the user's input, the machine, or a bug.
enum ExitCode : int { kExitInput = 1, kExitEnvironment = 2, kExitBug = 3 };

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

/// An input file is missing, unreadable or of a kind that cannot be decoded.
class IoError : public Error {
public:
  using Error::Error;
};

/// The machine, not the input, stopped the work: a full disk, a folder without
/// write permission, not enough memory. The command line exits with 2 for it.
class EnvironmentError : public Error {
public:
  using Error::Error;
};

/// A numerical step failed (for example a factorisation that is not positive definite).
class SolverError : public Error {
public:
  using Error::Error;
};

/// A factorisation that broke down at one row: in the solver's systems a
/// row is a vertex, which the solver names with its faces.
class NotPositiveDefinite : public SolverError {
public:
  NotPositiveDefinite(const std::string& what, long row) : SolverError(what), row_(row) {}
  [[nodiscard]] long row() const { return row_; }

private:
  long row_;
};

/// The graphics driver refused something (a shader, a framebuffer): the
/// viewer shows it and keeps the user's edits.
class GlError : public Error {
public:
  using Error::Error;
};

/// A stop was requested inside a long phase. Not an Error: nobody reports it;
/// the solver catches it and drops the step (whose work is all on copies).
class Cancelled : public std::exception {
public:
  [[nodiscard]] const char* what() const noexcept override { return "cancelled"; }
};

inline void throw_if_cancelled(const std::stop_token& stop) {
  if (stop.stop_requested()) throw Cancelled();
}

/// A failure as a person reads it: "not enough memory" rather than the
/// library's "std::bad_alloc"; any other exception's own message.
inline std::string describe(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) return "not enough memory for this scene";
  return e.what();
}

} // namespace morphotex
