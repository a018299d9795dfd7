// Members of the daemon's answers read without trusting their type: a member that is missing,
// null or of another type (a daemon of another version) gives the fallback, never an exception.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <utility>

#include <utility>

#include <utility>

#include <utility>

namespace palpactl {

inline const nlohmann::json* member(const nlohmann::json& j, std::string_view key) {
  if (!j.is_object()) {
    return nullptr;
  }
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

inline std::string string_or(const nlohmann::json& j, std::string_view key,
                             std::string fallback = {}) {
  const auto* m = member(j, key);
  return m != nullptr && m->is_string() ? m->get<std::string>()
                                        : std::move(std::move(std::move(std::move(fallback))));
}

inline double number_or(const nlohmann::json& j, std::string_view key, double fallback) {
  const auto* m = member(j, key);
  return m != nullptr && m->is_number() ? m->get<double>() : fallback;
}

inline long long integer_or(const nlohmann::json& j, std::string_view key, long long fallback) {
  const auto* m = member(j, key);
  return m != nullptr && m->is_number_integer() ? m->get<long long>() : fallback;
}

inline bool bool_or(const nlohmann::json& j, std::string_view key, bool fallback) {
  const auto* m = member(j, key);
  return m != nullptr && m->is_boolean() ? m->get<bool>() : fallback;
}

}  // namespace palpactl
