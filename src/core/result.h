#pragma once
// Failures a user causes (bad file, open mesh, infeasible balance, printer timeout) are
// values: a Result<T> holds either a T or an Error with a code, a message and a place.
// Programming errors are asserts, not Results. Header-only (the rolypoly_base target), so
// that printer/ shares it without depending on the rest of the library.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace rolypoly {

enum class ErrorCode {
  kInvalidArgument,  // a flag or option value the user gave is wrong
  kIo,               // a file could not be opened, read or written
  kParse,            // a file's content is malformed
  kLimit,            // a file exceeds a documented safety limit
  kUnsupported,      // a valid input we do not handle (format variant, unit)
  kInvalidMesh,      // the mesh cannot be made a closed solid
  kInfeasible,       // no design satisfies the constraints
  kNotSelfRighting,  // the toy would not right itself
  kDevice,           // serial port or USB device failure
  kProtocol,         // printer protocol failure (resend limit, fatal error, reset)
  kTimeout,          // a device did not answer in time
  kCancelled,        // the user asked to stop
  kExternalTool,     // a program we ran (a slicer) failed
};

inline const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kIo:
      return "i/o error";
    case ErrorCode::kParse:
      return "parse error";
    case ErrorCode::kLimit:
      return "limit exceeded";
    case ErrorCode::kUnsupported:
      return "unsupported";
    case ErrorCode::kInvalidMesh:
      return "invalid mesh";
    case ErrorCode::kInfeasible:
      return "infeasible";
    case ErrorCode::kNotSelfRighting:
      return "not self-righting";
    case ErrorCode::kDevice:
      return "device error";
    case ErrorCode::kProtocol:
      return "protocol error";
    case ErrorCode::kTimeout:
      return "timeout";
    case ErrorCode::kCancelled:
      return "cancelled";
    case ErrorCode::kExternalTool:
      return "external tool failed";
  }
  return "error";
}

struct Error {
  ErrorCode code = ErrorCode::kInvalidArgument;
  std::string message;  // what went wrong and what to do, one or two sentences
  std::string where;    // "file.stl", "file.stl:12", "file.stl: byte 84", "triangle 17"

  // "where: message", or just the message when there is no place.
  std::string describe() const { return where.empty() ? message : where + ": " + message; }
};

inline Error make_error(ErrorCode code, std::string message, std::string where = {}) {
  return Error{code, std::move(message), std::move(where)};
}

struct Unit {};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : state_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    assert(ok() && "Result::value() on an error");
    return std::get<0>(state_);
  }
  T& value() & {
    assert(ok() && "Result::value() on an error");
    return std::get<0>(state_);
  }
  T&& value() && {
    assert(ok() && "Result::value() on an error");
    return std::get<0>(std::move(state_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const {
    assert(!ok() && "Result::error() on a value");
    return std::get<1>(state_);
  }

 private:
  std::variant<T, Error> state_;
};

using Status = Result<Unit>;

inline Status ok_status() { return Status(Unit{}); }

}  // namespace rolypoly
