// Parameter trees: a scenario's parameters as named sections, each a reflected Params struct
// (core/params.hpp). A tree type has
//   template <class Self, class F> static void sections(Self& s, F&& f) { f("plant", s.plant); ... }
// From it come dotted overrides ("controller.delta1=25,10"), nested JSON in and out, validation
// with the section named, and `describe`. Not embedded.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/io/params_io.hpp"

namespace frictionctl::io {

template <typename Tree>
std::vector<std::string> section_names() {
  std::vector<std::string> names;
  Tree t{};
  Tree::sections(t, [&names](const char* name, const auto&) { names.emplace_back(name); });
  return names;
}

template <typename Tree>
std::vector<std::string> dotted_keys() {
  std::vector<std::string> keys;
  Tree t{};
  Tree::sections(t, [&keys](const char* sec, const auto& params) {
    using P = std::decay_t<decltype(params)>;
    for (const auto& f : field_names<P>()) keys.push_back(std::string(sec) + "." + f);
  });
  return keys;
}

namespace detail {
[[noreturn]] void throw_unknown_section(const std::string& key, const std::vector<std::string>& sections,
                                        const std::vector<std::string>& dotted);

template <typename Tree, typename Fn>
void with_section(Tree& tree, const std::string& dotted, Fn&& fn) {
  const auto dot = dotted.find('.');
  const std::string sec = dot == std::string::npos ? dotted : dotted.substr(0, dot);
  const std::string key = dot == std::string::npos ? std::string() : dotted.substr(dot + 1);
  bool found = false;
  Tree::sections(tree, [&](const char* name, auto& params) {
    if (found || sec != name) return;
    found = true;
    if (key.empty()) {
      throw std::invalid_argument("'" + dotted + "' names a section; use " + sec + ".<parameter>");
    }
    try {
      fn(params, key, std::string(name) + ".");
    } catch (const UnknownKey&) {
      // Re-raise with a suggestion among all dotted keys, which also catches a wrong section.
      throw_unknown_section(dotted, section_names<Tree>(), dotted_keys<Tree>());
    }
  });
  if (!found) throw_unknown_section(dotted, section_names<Tree>(), dotted_keys<Tree>());
}
}  // namespace detail

/// "section.field" = text (numbers, booleans, comma-separated arrays).
template <typename Tree>
void set_dotted(Tree& tree, const std::string& dotted, const std::string& text) {
  detail::with_section(tree, dotted, [&text](auto& params, const std::string& key, const std::string& prefix) {
    set_field_text(params, key, text, prefix);
  });
}

/// "section.field" = JSON value.
template <typename Tree>
void set_dotted(Tree& tree, const std::string& dotted, const nlohmann::json& value) {
  detail::with_section(tree, dotted, [&value](auto& params, const std::string& key, const std::string& prefix) {
    set_field(params, key, value, prefix);
  });
}

/// Applies a nested object {"plant": {"m": 2}, "controller.delta1": [25, 10]} (both forms accepted).
template <typename Tree>
void update_tree(Tree& tree, const nlohmann::json& obj) {
  if (!obj.is_object()) throw std::invalid_argument("parameters: expected a JSON object, got " + detail::short_dump(obj));
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (it.value().is_object()) {
      for (auto jt = it.value().begin(); jt != it.value().end(); ++jt)
        set_dotted(tree, it.key() + "." + jt.key(), jt.value());
    } else {
      set_dotted(tree, it.key(), it.value());
    }
  }
}

/// {"plant": {...}, "controller": {...}, ...}
template <typename Tree>
nlohmann::json tree_to_json(const Tree& tree) {
  nlohmann::json j = nlohmann::json::object();
  Tree::sections(tree, [&j](const char* name, const auto& params) { j[name] = to_json(params); });
  return j;
}

/// {"plant": [{"name", "value", "unit", "doc", "range"}, ...], ...}
template <typename Tree>
nlohmann::json tree_describe(const Tree& tree) {
  nlohmann::json j = nlohmann::json::object();
  Tree::sections(tree, [&j](const char* name, const auto& params) { j[name] = describe(params); });
  return j;
}

/// Validates every section; throws std::invalid_argument "section.field = v: rule".
template <typename Tree>
void validate_tree(const Tree& tree) {
  Tree::sections(tree, [](const char* name, const auto& params) {
    throw_if_invalid(params, std::string(name) + ".");
  });
}

}  // namespace frictionctl::io
