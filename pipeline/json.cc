#include "pipeline/json.h"

#include <cmath>
#include <cstdio>

namespace povscan::pipeline {

Json Json::Array() {
  Json j;
  j.v_ = Arr{};
  return j;
}

Json Json::Object() {
  Json j;
  j.v_ = Obj{};
  return j;
}

Json& Json::Push(Json v) {
  std::get<Arr>(v_).items.push_back(std::move(v));
  return *this;
}

Json& Json::Set(const std::string& key, Json v) {
  std::get<Obj>(v_).items.emplace_back(key, std::move(v));
  return *this;
}

namespace {
std::string Quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}
}  // namespace

std::string Json::Dump(int indent) const {
  const std::string pad(indent + 2, ' '), end_pad(indent, ' ');
  if (std::holds_alternative<std::monostate>(v_)) return "null";
  if (auto b = std::get_if<bool>(&v_)) return *b ? "true" : "false";
  if (auto d = std::get_if<double>(&v_)) {
    if (!std::isfinite(*d)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.10g", *d);
    return buf;
  }
  if (auto s = std::get_if<std::string>(&v_)) return Quote(*s);
  if (auto a = std::get_if<Arr>(&v_)) {
    if (a->items.empty()) return "[]";
    std::string o = "[";
    for (size_t i = 0; i < a->items.size(); ++i)
      o += (i ? ", " : "") + a->items[i].Dump(indent + 2);
    return o + "]";
  }
  const auto& obj = std::get<Obj>(v_);
  if (obj.items.empty()) return "{}";
  std::string o = "{\n";
  for (size_t i = 0; i < obj.items.size(); ++i) {
    o += pad + Quote(obj.items[i].first) + ": " + obj.items[i].second.Dump(indent + 2);
    o += i + 1 < obj.items.size() ? ",\n" : "\n";
  }
  return o + end_pad + "}";
}

}  // namespace povscan::pipeline
