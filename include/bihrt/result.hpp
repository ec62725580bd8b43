// Result<T>: a value or an Error, the way the library reports what is wrong with its input.
//
// The library never prints or exits. A bad file or argument is the caller's business, so it is
// returned as an Error whose message names the file, the line and what was wrong; a broken
// invariant is a bug and is asserted instead.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace bihrt {

/// What went wrong, as one line a user can act on ("hand_03.obj:17: index 900 out of range").
struct Error {
  std::string message;
};

/// Formats "file:line: what" (or "file: what" when line is 0).
inline Error error_at(const std::string& file, std::size_t line, const std::string& what) {
  if (line == 0) return Error{file + ": " + what};
  return Error{file + ":" + std::to_string(line) + ": " + what};
}

/// A value of type T, or the Error that prevented it.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}
  Result(Error error) : state_(std::move(error)) {}

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(state_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(state_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(state_));
  }
  const Error& error() const {
    assert(!ok());
    return std::get<1>(state_);
  }

  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Error> state_;
};

/// Success, or the Error that prevented it.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), failed_(true) {}

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    assert(failed_);
    return error_;
  }

 private:
  Error error_;
  bool failed_ = false;
};

}  // namespace bihrt
