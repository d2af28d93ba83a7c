// The project's errors. The library throws oanet::Error with a message that names the input that
// was wrong and what to do; only the CLI catches, prints it, and exits non-zero.
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace oanet {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A backend cannot run a batch of this shape (B, N) within its device's or the host's memory: thrown
// before anything is allocated, naming the sizes and the limits. Callers that know which pairs
// make up the batch rethrow it with the file and the pairs in front (ShapeTooLarge::in).
class ShapeTooLarge : public Error {
 public:
  using Error::Error;
  ShapeTooLarge in(const std::string& where) const { return ShapeTooLarge(where + ": " + what()); }
};

namespace detail {
template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace detail

}  // namespace oanet

// OANET_CHECK(cond, parts...): throws oanet::Error("<parts...>") when |cond| is false.
#define OANET_CHECK(cond, ...)                                            \
  do {                                                                    \
    if (!(cond)) throw ::oanet::Error(::oanet::detail::concat(__VA_ARGS__)); \
  } while (0)
