#pragma once
// Settings structs <-> JSON, for every config file of the library: a struct lists its fields
// once, as calls f(section, key, field) of a `for_each_field(settings, f)` (section "" is the
// top level); these helpers read a document into such a struct, refusing unknown keys and
// values of the wrong type with a ConfigError that names the field, and write one back.
// Private to the library.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>

#include "ironbag/core/error.hpp"

namespace ironbag::detail {

inline std::string qualified(std::string_view section, std::string_view key) {
  return section.empty() ? std::string(key) : std::string(section) + "." + std::string(key);
}

[[noreturn]] inline void wrong_type(const std::string& origin, const std::string& name, std::string_view expected,
                                    const nlohmann::json& node) {
  // Scalars are shown with their value, structures and null by their type only.
  const bool show_value = node.is_primitive() && !node.is_null();
  throw ConfigError(origin + ": '" + name + "' must be " + std::string(expected) + " (got " +
                    std::string(node.type_name()) + (show_value ? " " + node.dump() : std::string()) + ")");
}

/// A JSON integer within [lo, hi] (nlohmann keeps non-negative integers as unsigned).
inline long long read_integer(const nlohmann::json& node, const std::string& origin, const std::string& name,
                              long long lo, long long hi) {
  const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!node.is_number_integer()) wrong_type(origin, name, expected, node);
  if (node.is_number_unsigned()) {
    const auto value = node.get<std::uint64_t>();
    if (value > static_cast<std::uint64_t>(hi)) wrong_type(origin, name, expected, node);
    return static_cast<long long>(value);
  }
  const auto value = node.get<std::int64_t>();
  if (value < lo || value > hi) wrong_type(origin, name, expected, node);
  return value;
}

inline void read_value(const nlohmann::json& node, const std::string& origin, const std::string& name, double& out) {
  if (!node.is_number()) wrong_type(origin, name, "a number", node);
  out = node.get<double>();
}
inline void read_value(const nlohmann::json& node, const std::string& origin, const std::string& name, int& out) {
  out = static_cast<int>(
      read_integer(node, origin, name, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}
inline void read_value(const nlohmann::json& node, const std::string& origin, const std::string& name, long long& out) {
  out = read_integer(node, origin, name, std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max());
}
inline void read_value(const nlohmann::json& node, const std::string& origin, const std::string& name,
                       std::uint64_t& out) {
  if (!node.is_number_unsigned()) wrong_type(origin, name, "a non-negative integer (64-bit)", node);
  out = node.get<std::uint64_t>();
}
inline void read_value(const nlohmann::json& node, const std::string& origin, const std::string& name, bool& out) {
  if (!node.is_boolean()) wrong_type(origin, name, "true or false", node);
  out = node.get<bool>();
}

inline void read_value(const nlohmann::json& node, const std::string& origin, const std::string& name,
                       std::string& out) {
  if (!node.is_string()) wrong_type(origin, name, "a string", node);
  out = node.get<std::string>();
}

/// Runs f(); a ConfigError it throws comes back with `origin` (the file or argument that held
/// the settings) in front of its message.
template <class F>
void with_origin(const std::string& origin, F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    throw ConfigError(origin + ": " + e.what());
  }
}

/// The document of `text`, which must be a JSON object.
inline nlohmann::json parse_object(const std::string& text, const std::string& origin, std::string_view what) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number too large for a double
    throw ConfigError(origin + ": invalid JSON: " + e.what());
  }
  if (!root.is_object())
    throw ConfigError(origin + ": " + std::string(what) + " must be a JSON object (got " +
                      std::string(root.type_name()) + ")");
  return root;
}

/// Reads every field that `root` holds into `settings` (the others keep their values), after
/// checking that `root` holds no other key.
template <class S, class ForEach>
void read_fields(const nlohmann::json& root, const std::string& origin, S& settings, ForEach for_each_field) {
  std::set<std::string> sections, names;
  for_each_field(settings, [&](const char* section, const char* key, auto&) {
    if (*section != '\0') sections.insert(section);
    names.insert(qualified(section, key));
  });
  for (const auto& [name, node] : root.items()) {
    if (sections.count(name) != 0) {
      if (!node.is_object()) wrong_type(origin, name, "an object", node);
      for (const auto& item : node.items())
        if (names.count(qualified(name, item.key())) == 0)
          throw ConfigError(origin + ": unknown key '" + qualified(name, item.key()) + "'");
    } else if (names.count(name) == 0) {
      throw ConfigError(origin + ": unknown key '" + name + "'");
    }
  }
  for_each_field(settings, [&](const char* section, const char* key, auto& field) {
    const nlohmann::json* parent = &root;
    if (*section != '\0') {
      const auto it = root.find(section);
      if (it == root.end()) return;
      parent = &*it;
    }
    const auto it = parent->find(key);
    if (it != parent->end()) read_value(*it, origin, qualified(section, key), field);
  });
}

/// Every field of `settings` as a JSON object, in the order listed.
template <class S, class ForEach>
nlohmann::ordered_json write_fields(const S& settings, ForEach for_each_field) {
  nlohmann::ordered_json root = nlohmann::ordered_json::object();
  for_each_field(settings, [&](const char* section, const char* key, const auto& field) {
    if (*section == '\0')
      root[key] = field;
    else
      root[section][key] = field;
  });
  return root;
}

}  // namespace ironbag::detail
