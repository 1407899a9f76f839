#pragma once
// A minimal ordered JSON builder for reports (no parsing; povscan only writes JSON).

#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace povscan::pipeline {

/// A JSON value: null, bool, number, string, array or object (keys keep insertion order).
class Json {
 public:
  Json() = default;                                           ///< null
  Json(bool b) : v_(b) {}                                     ///< boolean
  Json(double d) : v_(d) {}                                   ///< number
  Json(int i) : v_(static_cast<double>(i)) {}                 ///< number
  Json(long i) : v_(static_cast<double>(i)) {}                ///< number
  Json(unsigned long i) : v_(static_cast<double>(i)) {}       ///< number
  Json(long long i) : v_(static_cast<double>(i)) {}           ///< number
  Json(unsigned long long i) : v_(static_cast<double>(i)) {}  ///< number
  Json(const char* s) : v_(std::string(s)) {}                 ///< string
  Json(std::string s) : v_(std::move(s)) {}                   ///< string
  /// An empty array / object.
  static Json Array();
  static Json Object();
  /// Appends to an array.
  Json& Push(Json v);
  /// Sets a key of an object (appends; keys are not de-duplicated).
  Json& Set(const std::string& key, Json v);
  /// Serialises with two-space indentation. Non-finite numbers become null.
  std::string Dump(int indent = 0) const;

 private:
  struct Arr {
    std::vector<Json> items;
  };
  struct Obj {
    std::vector<std::pair<std::string, Json>> items;
  };
  std::variant<std::monostate, bool, double, std::string, Arr, Obj> v_;
};

}  // namespace povscan::pipeline
