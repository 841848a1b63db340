// Errors that reach the user as one line. The exit code says whose fault it was:
// 2 for bad usage or bad input, 1 for a failure while running.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace rowtrace {

class Error : public std::runtime_error {
 public:
  Error(const std::string& message, int exit_code)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// Bad option or impossible combination of options.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message, 2) {}
};

// Where in an input file something went wrong. line/column are 1-based; 0 means unknown.
struct FileLoc {
  std::string file;
  int line = 0;
  int column = 0;
  std::string ToString() const;
};

// Malformed, missing or unreadable input; the message starts with "file:line:col: ".
class InputError : public Error {
 public:
  InputError(const FileLoc& loc, const std::string& message)
      : Error(loc.ToString() + ": " + message, 2), loc_(loc) {}
  explicit InputError(const std::string& message) : Error(message, 2) {}
  const FileLoc& loc() const { return loc_; }

 private:
  FileLoc loc_;
};

// Something failed while running (I/O, a dead rank, a library error).
// Text from an input as a message shows it: in single quotes, at most 60 bytes (then
// "..."), printable ASCII and well-formed UTF-8 as they are, any other byte as \xNN, so
// that no input can break the one-line error or the terminal.
std::string Quoted(std::string_view text);

class RuntimeFailure : public Error {
 public:
  explicit RuntimeFailure(const std::string& message) : Error(message, 1) {}
};

}  // namespace rowtrace
