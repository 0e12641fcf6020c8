// Error types of boms. Every error says what was expected, what was found and
// where (a file, a key, a line, an argument), so a user can fix the input.
#pragma once

#include <stdexcept>
#include <string>

namespace boms {

// Base of every error boms throws on purpose. what() is the full message:
// "<where>: expected <expected>, found <found>".
class Error : public std::runtime_error {
 public:
  Error(std::string where, std::string expected, std::string found);
  const std::string& where() const { return where_; }        // file, key, argument
  const std::string& expected() const { return expected_; }  // what a valid input looks like
  const std::string& found() const { return found_; }        // what was actually there

 private:
  std::string where_, expected_, found_;
};

// Bad input from the user: CLI values, data, files, API arguments.
class InputError : public Error {
  using Error::Error;
};
// A configuration file or key that is missing, unknown or of the wrong type.
class ConfigError : public Error {
  using Error::Error;
};
// A numerical failure the caller should know about (non-PSD kernel matrix, ...).
class NumericalError : public Error {
  using Error::Error;
};
// A file that cannot be read or written.
class IoError : public Error {
  using Error::Error;
};

// Throws InputError(where, expected, found) unless cond holds.
void require(bool cond, const std::string& where, const std::string& expected, const std::string& found);
// require() for hot paths (the selector's ask/tell): the message arguments are
// evaluated only when the check fails, so a passing check formats nothing.
#define BOMS_REQUIRE(cond, where, expected, found)                       \
  do {                                                                   \
    if (!(cond)) throw ::boms::InputError((where), (expected), (found)); \
  } while (0)

// The same for a configuration value: ConfigError, like a value of the wrong
// type, so a config file's out-of-range and wrong-typed values are one kind of error.
void require_config(bool cond, const std::string& where, const std::string& expected,
                    const std::string& found);

}  // namespace boms
