#pragma once
// Reading a JSON document that nobody promised is well formed: each value is taken through a
// Node that knows its path ("settings.print.layer_height_mm", "regions[3].cells[0]"), so that
// a missing key, a wrong type or a value out of range becomes one error that names the field.
// Private to the record module.

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/vec.h"

namespace rolypoly::record {

// Thrown by Node and caught at the record's boundary, where it becomes a kParse Result.
struct FieldError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Node {
 public:
  Node(const nlohmann::json& value, std::string path) : value_(&value), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  bool has(const char* key) const { return value_->is_object() && value_->contains(key); }
  bool is_null() const { return value_->is_null(); }
  // A key that may be absent or null.
  bool has_value(const char* key) const { return has(key) && !value_->at(key).is_null(); }

  Node operator[](const char* key) const {
    if (!value_->is_object()) fail("is not an object");
    const auto it = value_->find(key);
    if (it == value_->end())
      throw FieldError((path_.empty() ? std::string(key) : path_ + "." + key) + " is missing");
    return Node(*it, path_.empty() ? std::string(key) : path_ + "." + key);
  }
  Node item(std::size_t i) const {
    if (!value_->is_array()) fail("is not an array");
    if (i >= value_->size()) fail("has too few elements");
    return Node((*value_)[i], path_ + "[" + std::to_string(i) + "]");
  }
  std::size_t size() const {
    if (!value_->is_array()) fail("is not an array");
    return value_->size();
  }

  double number() const {
    if (!value_->is_number()) fail("is not a number");
    const double v = value_->get<double>();
    if (!std::isfinite(v)) fail("is not finite");
    return v;
  }
  double number(double lo, double hi) const {
    const double v = number();
    if (!(v >= lo && v <= hi))
      fail("is " + std::to_string(v) + ", outside " + std::to_string(lo) + " … " +
           std::to_string(hi));
    return v;
  }
  // A JSON integer in [lo, hi]: a float or a huge number would be undefined behaviour in the
  // conversion.
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const {
    if (!value_->is_number_integer()) fail("is not an integer");
    const std::int64_t v =
        value_->is_number_unsigned()
            ? (value_->get<std::uint64_t>() >
                       static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                   ? std::numeric_limits<std::int64_t>::max()
                   : static_cast<std::int64_t>(value_->get<std::uint64_t>()))
            : value_->get<std::int64_t>();
    if (v < lo || v > hi)
      fail("is " + std::to_string(v) + ", outside " + std::to_string(lo) + " … " +
           std::to_string(hi));
    return v;
  }
  int int32(int lo, int hi) const { return static_cast<int>(integer(lo, hi)); }
  std::size_t count() const { return static_cast<std::size_t>(integer(0, std::int64_t{1} << 40)); }
  bool boolean() const {
    if (!value_->is_boolean()) fail("is not true or false");
    return value_->get<bool>();
  }
  std::string text() const {
    if (!value_->is_string()) fail("is not a string");
    return value_->get<std::string>();
  }
  Vec2 vec2() const { return {item(0).number(), item(1).number()}; }
  Vec3 vec3() const { return {item(0).number(), item(1).number(), item(2).number()}; }
  Mat3 mat3() const {
    Mat3 m;
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t k = 0; k < 3; ++k)
        m(static_cast<int>(i), static_cast<int>(k)) = item(i).item(k).number();
    return m;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw FieldError((path_.empty() ? std::string("the document") : path_) + " " + what);
  }

 private:
  const nlohmann::json* value_;
  std::string path_;
};

}  // namespace rolypoly::record
