// The apps' command-line reading: arguments one at a time, a flag's value from the
// argument after it. A flag without its value ends the program with status 2 and
// "APP: FLAG needs a value", as every app documents in --help.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace vlcloc::cli {

class ArgReader {
 public:
  ArgReader(const char* app, int argc, char** argv) : app_(app), argc_(argc), argv_(argv) {}

  // Moves to the next argument; false when there is none.
  bool next() {
    if (++i_ >= argc_) return false;
    arg_ = argv_[i_];
    return true;
  }
  const std::string& arg() const { return arg_; }

  // The current flag's value: the next argument, consumed.
  std::string value() {
    if (i_ + 1 >= argc_) {
      std::fprintf(stderr, "%s: %s needs a value\n", app_, arg_.c_str());
      std::exit(2);
    }
    return argv_[++i_];
  }
  // The current flag's value as a whole number in [lo, hi]; anything else ends the
  // program with status 2 and "APP: FLAG takes a whole number from LO to HI".
  int int_value(int lo, int hi) {
    const std::string v = value();
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || !end || *end || n < lo || n > hi) {
      std::fprintf(stderr, "%s: %s takes a whole number from %d to %d\n", app_, arg_.c_str(), lo, hi);
      std::exit(2);
    }
    return static_cast<int>(n);
  }
  // The next argument without consuming it (an optional value), or nullptr.
  const char* peek() const { return i_ + 1 < argc_ ? argv_[i_ + 1] : nullptr; }
  void skip() { ++i_; }

 private:
  const char* app_;
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string arg_;
};

}  // namespace vlcloc::cli
