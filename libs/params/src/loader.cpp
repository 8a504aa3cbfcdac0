// ROS 2 parameter files and `key:=value` overrides into a Registry.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <system_error>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"
#include "detail.hpp"

namespace amr::params {

namespace {

constexpr std::string_view kParamsKey = "ros__parameters";

struct Context {
  std::string source;  // file path or "command line"
  std::string node;    // as the caller spelled it, for messages
  bool use_marks = true;
  std::vector<std::string> errors;

  std::string where(const YAML::Mark& mark) const {
    if (!use_marks || mark.is_null()) return source + ": ";
    return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
           ": ";
  }
  void error(const YAML::Mark& mark, const std::string& message) {
    errors.push_back(where(mark) + message);
  }
};

// Quoted scalars carry the non-specific tag "!" (or an explicit one); plain ones carry "?".
bool isPlain(const YAML::Node& node) {
  return node.Tag() == "?";
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar: {
      std::string text = node.Scalar();
      if (text.size() > 60) text = text.substr(0, 57) + "...";
      if (isPlain(node)) return text.empty() ? "an empty value" : text;
      return detail::quote(text) + " (a quoted string)";
    }
    default:
      return "an empty value";
  }
}

// Where to point at: an empty value has no position of its own (yaml-cpp puts it on the next
// token), so use its key.
YAML::Mark markOf(const YAML::Node& node, const YAML::Mark& fallback) {
  if (node.IsNull() || node.Mark().is_null()) return fallback;
  return node.Mark();
}

std::optional<bool> parseBool(std::string_view s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

bool allDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

enum class IntParse { kOk, kNotInt, kOverflow };

IntParse parseInt(std::string_view s, std::int64_t& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const std::string_view digits = !s.empty() && s.front() == '-' ? s.substr(1) : s;
  if (!allDigits(digits)) return IntParse::kNotInt;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) return IntParse::kOverflow;
  return ec == std::errc() && ptr == s.data() + s.size() ? IntParse::kOk : IntParse::kNotInt;
}

// YAML 1.2 core schema floats (and integers, which ROS 2 accepts for doubles).
std::optional<double> parseDouble(std::string_view s) {
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  bool negative = false;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  if (s == ".inf" || s == ".Inf" || s == ".INF") {
    return negative ? -std::numeric_limits<double>::infinity()
                    : std::numeric_limits<double>::infinity();
  }
  const auto e = s.find_first_of("eE");
  const std::string_view mantissa = s.substr(0, e);
  const auto dot = mantissa.find('.');
  const std::string_view whole = mantissa.substr(0, dot);
  const std::string_view fraction =
      dot == std::string_view::npos ? std::string_view{} : mantissa.substr(dot + 1);
  if (whole.empty() && fraction.empty()) return std::nullopt;
  if ((!whole.empty() && !allDigits(whole)) || (!fraction.empty() && !allDigits(fraction))) {
    return std::nullopt;
  }
  if (e != std::string_view::npos) {
    std::string_view exponent = s.substr(e + 1);
    if (!exponent.empty() && (exponent.front() == '+' || exponent.front() == '-')) {
      exponent.remove_prefix(1);
    }
    if (!allDigits(exponent)) return std::nullopt;
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return negative ? -value : value;
}

Type elementType(Type type) {
  switch (type) {
    case Type::DoubleArray:
      return Type::Double;
    case Type::IntArray:
      return Type::Int;
    case Type::StringArray:
      return Type::String;
    default:
      return type;
  }
}

bool isVector(Type type) {
  return type == Type::DoubleArray || type == Type::IntArray || type == Type::StringArray;
}

// One scalar for `entry` (or one element of a vector entry); records an error and returns
// nullopt when it does not fit.
std::optional<Value> convertElement(const Entry& entry, const YAML::Node& node,
                                    const YAML::Mark& mark, const std::string& prefix, bool element,
                                    Context& ctx) {
  const auto fail = [&](const std::string& note = {}) -> std::optional<Value> {
    ctx.error(mark, prefix + "expected " + detail::expectedText(entry, element) + ", got " +
                        describe(node) + note);
    return std::nullopt;
  };
  if (!node.IsScalar()) return fail();
  const std::string& text = node.Scalar();
  const bool plain = isPlain(node);
  switch (elementType(entry.type)) {
    case Type::Bool: {
      const auto v = plain ? parseBool(text) : std::nullopt;
      if (!v) return fail();
      return Value(*v);
    }
    case Type::Int: {
      std::int64_t v = 0;
      const IntParse result = plain ? parseInt(text, v) : IntParse::kNotInt;
      if (result == IntParse::kOverflow) return fail(" (outside the 64-bit range)");
      if (result != IntParse::kOk) return fail();
      if (entry.is_int32 && (v < std::numeric_limits<std::int32_t>::min() ||
                             v > std::numeric_limits<std::int32_t>::max())) {
        return fail(" (outside the 32-bit range)");
      }
      if (!detail::inRange(entry, v)) return fail();
      return Value(v);
    }
    case Type::Double: {
      const auto v = plain ? parseDouble(text) : std::nullopt;
      if (!v) return fail();
      if (std::isnan(*v)) return fail(" (not a number)");
      if (!detail::inRange(entry, *v)) return fail();
      return Value(*v);
    }
    case Type::String:
    case Type::Enum:
      if (!detail::isAllowed(entry, text)) return fail();
      return Value(text);
    default:
      return fail();
  }
}

template <typename T>
std::optional<Value> convertVector(const Entry& entry, const YAML::Node& node,
                                   const YAML::Mark& mark, const std::string& prefix,
                                   Context& ctx) {
  std::vector<T> out;
  bool ok = true;
  std::size_t i = 0;
  for (const auto& item : node) {
    const std::string where = prefix + "element [" + std::to_string(i++) + "]: ";
    const auto v = convertElement(entry, item, markOf(item, mark), where, true, ctx);
    if (v) {
      out.push_back(std::get<T>(*v));
    } else {
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return Value(std::move(out));
}

std::optional<Value> convert(const Entry& entry, const YAML::Node& node, const YAML::Mark& key_mark,
                             std::string_view node_name, Context& ctx) {
  const std::string prefix = detail::paramPrefix(entry.name, node_name);
  const YAML::Mark mark = markOf(node, key_mark);
  if (!isVector(entry.type)) return convertElement(entry, node, mark, prefix, false, ctx);
  if (!node.IsSequence()) {
    ctx.error(mark, prefix + "expected " + detail::expectedText(entry, false) + ", got " +
                        describe(node));
    return std::nullopt;
  }
  switch (entry.type) {
    case Type::DoubleArray:
      return convertVector<double>(entry, node, mark, prefix, ctx);
    case Type::IntArray:
      return convertVector<std::int64_t>(entry, node, mark, prefix, ctx);
    default:
      return convertVector<std::string>(entry, node, mark, prefix, ctx);
  }
}

std::optional<std::size_t> indexOf(const std::vector<Entry>& entries, std::string_view name) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].name == name) return i;
  }
  return std::nullopt;
}

// ---- node sections -----------------------------------------------------------------------

std::vector<std::string_view> segments(std::string_view path) {
  std::vector<std::string_view> out;
  while (!path.empty()) {
    const auto slash = path.find('/');
    const std::string_view part = path.substr(0, slash);
    if (!part.empty()) out.push_back(part);
    if (slash == std::string_view::npos) break;
    path.remove_prefix(slash + 1);
  }
  return out;
}

// ROS 2 wildcards: "**" matches any number of path segments, "*" exactly one.
bool matchFrom(const std::vector<std::string_view>& pattern, std::size_t p,
               const std::vector<std::string_view>& name, std::size_t n) {
  if (p == pattern.size()) return n == name.size();
  if (pattern[p] == "**") {
    for (std::size_t k = n; k <= name.size(); ++k) {
      if (matchFrom(pattern, p + 1, name, k)) return true;
    }
    return false;
  }
  if (n == name.size()) return false;
  if (pattern[p] != "*" && pattern[p] != name[n]) return false;
  return matchFrom(pattern, p + 1, name, n + 1);
}

bool pathMatches(std::string_view pattern, std::string_view fqn) {
  return matchFrom(segments(pattern), 0, segments(fqn), 0);
}

bool isWildcard(std::string_view path) {
  return path.find('*') != std::string_view::npos;
}

// "planner" is "/planner": a plain name is a node in the root namespace.
std::string normalizeFqn(std::string_view name) {
  std::string out;
  for (const auto part : segments(name))
    out += "/" + std::string(part);
  return out.empty() ? "/" : out;
}

struct Section {
  std::string path;  // normalised, e.g. "/robot1/planner" or "/**"
  YAML::Node params;
  YAML::Mark mark;
};

void collectSections(const YAML::Node& map, const std::string& path, const std::string& fqn,
                     std::vector<Section>& sections, Context& ctx) {
  for (const auto& item : map) {
    const YAML::Node& key = item.first;
    const YAML::Node& value = item.second;
    if (!key.IsScalar()) continue;
    const std::string& name = key.Scalar();
    if (name == kParamsKey) {
      if (path.empty()) {
        ctx.error(key.Mark(), "'ros__parameters' must be under a node name");
      } else {
        sections.push_back({path, value, key.Mark()});
      }
      continue;
    }
    const std::string child = normalizeFqn(path + "/" + name);
    if (value.IsMap()) {
      collectSections(value, child, fqn, sections, ctx);
    } else if (!path.empty() && pathMatches(path, fqn)) {
      ctx.error(key.Mark(), "key '" + name + "' in the section of node '" + ctx.node +
                                "' is outside 'ros__parameters'");
    }
  }
}

struct Item {
  std::string name;  // dotted
  YAML::Node value;
  YAML::Mark key_mark;
};

// Nested maps are groups unless the map's own name is a declared parameter (then it is a
// wrongly typed value and convert() says so).
void flatten(const YAML::Node& map, const std::string& prefix, const std::vector<Entry>& entries,
             std::vector<Item>& out, Context& ctx) {
  for (const auto& item : map) {
    if (!item.first.IsScalar() || item.first.Scalar().empty()) {
      ctx.error(item.first.Mark(), "parameter names must be non-empty text");
      continue;
    }
    const std::string name =
        prefix.empty() ? item.first.Scalar() : prefix + "." + item.first.Scalar();
    if (item.second.IsMap() && !indexOf(entries, name)) {
      flatten(item.second, name, entries, out, ctx);
    } else {
      out.push_back({name, item.second, item.first.Mark()});
    }
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())))
    s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    s.remove_suffix(1);
  return s;
}

}  // namespace

LoadReport Registry::loadFile(const std::string& path, std::string_view node_fqn) {
  auto text = files::readTextFile(path, files::kMaxParamsFileBytes);
  if (!text) {
    const files::ReadError& e = text.error();
    if (e.kind == files::ReadErrorKind::kNotFound) {
      throw ParamError(path + ": parameter file not found");
    }
    throw ParamError(path + ": parameter file " + e.reason);
  }
  return loadString(text.value(), path, node_fqn);
}

LoadReport Registry::loadString(std::string_view yaml, std::string_view source,
                                std::string_view node_fqn) {
  Context ctx{std::string(source), std::string(node_fqn), true, {}};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ParamError(ctx.where(e.mark) + "invalid YAML: " + e.msg);
  }
  LoadReport report;
  if (!root.IsDefined() || root.IsNull()) return report;  // empty file: defaults
  if (!root.IsMap()) {
    throw ParamError(ctx.where(root.Mark()) +
                     "expected a map of node names at the top level, got " + describe(root));
  }

  const std::string fqn = normalizeFqn(node_fqn);
  std::vector<Section> sections;
  collectSections(root, "", fqn, sections, ctx);

  std::vector<const Section*> order;
  for (const auto& s : sections) {
    report.sections.push_back(s.path);
    if (isWildcard(s.path) && pathMatches(s.path, fqn)) order.push_back(&s);
  }
  for (const auto& s : sections) {
    if (!isWildcard(s.path) && s.path == fqn) order.push_back(&s);
  }

  std::vector<Staged> staged;
  for (const Section* section : order) {
    report.applied_sections.push_back(section->path);
    const bool wildcard = isWildcard(section->path);
    if (section->params.IsNull()) continue;
    if (!section->params.IsMap()) {
      ctx.error(markOf(section->params, section->mark), "'ros__parameters' of node '" + ctx.node +
                                                            "' must be a map, got " +
                                                            describe(section->params));
      continue;
    }
    std::vector<Item> items;
    flatten(section->params, "", entries_, items, ctx);
    std::map<std::string, YAML::Mark> seen;
    for (const auto& item : items) {
      const auto index = indexOf(entries_, item.name);
      if (!index) {
        if (wildcard) {
          report.ignored_wildcard_keys.push_back(item.name);
        } else {
          ctx.error(item.key_mark, detail::unknownMessage(item.name, ctx.node, entries_));
        }
        continue;
      }
      const auto [first, inserted] = seen.emplace(item.name, item.key_mark);
      if (!inserted) {
        ctx.error(item.key_mark, detail::paramPrefix(item.name, ctx.node) +
                                     "set twice in one section (first at line " +
                                     std::to_string(first->second.line + 1) + ")");
        continue;
      }
      if (auto value = convert(entries_[*index], item.value, item.key_mark, ctx.node, ctx)) {
        staged.push_back({*index, std::move(*value)});
      }
    }
  }
  if (!ctx.errors.empty()) throw ParamError(std::move(ctx.errors));
  apply(staged);
  report.values_set = staged.size();
  return report;
}

void Registry::setOverride(std::string_view argument, std::string_view node_fqn) {
  setOverrides({std::string(argument)}, node_fqn);
}

void Registry::setOverrides(const std::vector<std::string>& arguments, std::string_view node_fqn) {
  Context ctx{"command line", std::string(node_fqn), false, {}};
  std::vector<Staged> staged;
  for (const auto& argument : arguments) {
    const auto split = argument.find(":=");
    const std::string_view key = split == std::string::npos
                                     ? std::string_view{}
                                     : trim(std::string_view(argument).substr(0, split));
    if (key.empty()) {
      ctx.error(YAML::Mark::null_mark(),
                "malformed parameter override '" + argument + "' (expected key:=value)");
      continue;
    }
    const auto index = indexOf(entries_, key);
    if (!index) {
      ctx.error(YAML::Mark::null_mark(), detail::unknownMessage(key, ctx.node, entries_));
      continue;
    }
    const Entry& entry = entries_[*index];
    const std::string text(trim(std::string_view(argument).substr(split + 2)));
    if (text.empty() && entry.type == Type::String && detail::isAllowed(entry, text)) {
      staged.push_back({*index, std::string()});
      continue;
    }
    const bool textual = entry.type == Type::String || entry.type == Type::Enum;
    YAML::Node value;
    try {
      value = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      if (!textual) {
        ctx.error(YAML::Mark::null_mark(), detail::paramPrefix(entry.name, ctx.node) +
                                               "cannot read '" + text + "' as YAML: " + e.msg);
        continue;
      }
    }
    // A string parameter takes the text as written when YAML would read it as something else
    // (`unix:` is a map to YAML, `[a` an error): on a command line that is what the user meant.
    if (textual && !value.IsScalar()) value = YAML::Node(text);
    if (auto v = convert(entry, value, YAML::Mark::null_mark(), ctx.node, ctx)) {
      staged.push_back({*index, std::move(*v)});
    }
  }
  if (!ctx.errors.empty()) throw ParamError(std::move(ctx.errors));
  apply(staged);
}

}  // namespace amr::params
