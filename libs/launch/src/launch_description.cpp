#include <amr/launch/launch_description.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"

namespace amr::launch {
namespace {

std::string joinLines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) {
    if (!out.empty()) out += '\n';
    out += l;
  }
  return out;
}

bool isPlainIdentifier(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

bool isBoolOrNullWord(const std::string& s) {
  static const std::set<std::string> kWords = {
      "true", "True", "TRUE", "false", "False", "FALSE", "yes",  "Yes", "YES",
      "no",   "No",   "NO",   "on",    "On",    "ON",    "off",  "Off", "OFF",
      "y",    "Y",    "n",    "N",     "null",  "Null",  "NULL", "~"};
  return kWords.count(s) > 0;
}

bool isNumber(const std::string& s) {
  if (s.empty()) return false;
  std::istringstream in(s);
  double d = 0;
  in >> d;
  return !in.fail() && in.peek() == std::char_traits<char>::eof();
}

class Parser {
 public:
  Parser(std::string source, std::filesystem::path base_dir,
         std::vector<std::filesystem::path>& include_chain)
      : source_(std::move(source)), base_dir_(std::move(base_dir)), chain_(include_chain) {}

  LaunchDescription parse(std::string_view text) {
    YAML::Node root;
    try {
      root = YAML::Load(std::string(text));
    } catch (const YAML::Exception& e) {
      throw LaunchError(where(e.mark) + "YAML syntax error: " + e.msg);
    }
    LaunchDescription desc;
    desc.source = source_;
    if (!root.IsMap()) {
      errors_.push_back(where(root.Mark()) + "a launch file is a map with a 'nodes' list");
      throw LaunchError(errors_);
    }
    bool have_nodes = false;
    std::set<std::string> seen;
    for (const auto& kv : root) {
      const std::string key = keyOf(kv.first, seen, "top level");
      if (key == "include") {
        parseIncludes(kv.second, desc);
      } else if (key == "nodes") {
        have_nodes = true;
        parseNodes(kv.second, desc);
      } else if (key == "grace_period_s") {
        if (auto v = number(kv.second, key)) {
          if (*v < 0) {
            error(kv.second, "'grace_period_s' must be >= 0");
          } else {
            desc.grace_period_s = *v;
          }
        }
      } else if (!key.empty()) {
        error(kv.first,
              "unknown key '" + key + "' (expected 'nodes', 'include', 'grace_period_s')");
      }
    }
    if (!have_nodes && desc.nodes.empty()) error(root, "missing required key 'nodes'");
    if (!errors_.empty()) throw LaunchError(errors_);
    return desc;
  }

 private:
  std::string where(const YAML::Mark& m) const {
    if (m.is_null()) return source_ + ": ";
    return source_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
  }
  void error(const YAML::Node& n, const std::string& msg) {
    errors_.push_back(where(n.Mark()) + msg);
  }

  // Returns "" (after recording an error) for non-scalar or duplicate keys.
  std::string keyOf(const YAML::Node& k, std::set<std::string>& seen, const std::string& ctx) {
    if (!k.IsScalar()) {
      error(k, "keys must be plain strings (" + ctx + ")");
      return {};
    }
    std::string key = k.Scalar();
    if (!seen.insert(key).second) {
      error(k, "duplicate key '" + key + "' (" + ctx + ")");
      return {};
    }
    return key;
  }

  std::optional<std::string> string(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar() || n.Scalar().empty()) {
      error(n, "key '" + key + "' must be a non-empty string");
      return std::nullopt;
    }
    return n.Scalar();
  }
  std::optional<double> number(const YAML::Node& n, const std::string& key) {
    double v = 0;
    if (!n.IsScalar() || !isNumber(n.Scalar()) || !YAML::convert<double>::decode(n, v) ||
        !std::isfinite(v)) {
      error(n, "key '" + key + "' must be a finite number");
      return std::nullopt;
    }
    return v;
  }
  std::optional<bool> boolean(const YAML::Node& n, const std::string& key) {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      error(n, "key '" + key + "' must be a boolean (true/false)");
      return std::nullopt;
    }
    return v;
  }

  // Scalar text as the node runtime will read it back as YAML: quoted strings that would
  // otherwise turn into a bool, null, number or flow collection keep single quotes.
  std::string scalarText(const YAML::Node& n) {
    const std::string& s = n.Scalar();
    const bool quoted = n.Tag() == "!";
    if (quoted && (s.empty() || isBoolOrNullWord(s) || isNumber(s) || s.front() == '[' ||
                   s.front() == '{' || s.front() == '\'' || s.front() == '"' ||
                   s.find(": ") != std::string::npos || s.find(", ") != std::string::npos)) {
      std::string q = "'";
      for (char c : s) {
        q += c;
        if (c == '\'') q += '\'';
      }
      return q + "'";
    }
    return s;
  }

  void parameter(const std::string& key, const YAML::Node& v, NodeDescription& node) {
    if (v.IsNull()) {
      error(v, "parameter '" + key + "' has no value");
    } else if (v.IsScalar()) {
      node.parameters.emplace_back(key, scalarText(v));
    } else if (v.IsSequence()) {
      std::string text = "[";
      bool ok = true;
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].IsScalar()) {
          error(v[i], "parameter '" + key + "': list elements must be scalars");
          ok = false;
          break;
        }
        if (i > 0) text += ", ";
        text += scalarText(v[i]);
      }
      if (ok) node.parameters.emplace_back(key, text + "]");
    } else if (v.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : v) {
        const std::string sub = keyOf(kv.first, seen, "parameter '" + key + "'");
        if (!sub.empty()) parameter(key + "." + sub, kv.second, node);
      }
    }
  }

  std::string resolvePath(const std::string& p) const {
    std::filesystem::path path(p);
    if (path.is_absolute()) return path.lexically_normal().string();
    return (base_dir_ / path).lexically_normal().string();
  }

  // include: a path or a list of paths (relative to this file); their nodes are appended in
  // order, their grace_period_s is ignored.
  void parseIncludes(const YAML::Node& v, LaunchDescription& desc) {
    std::vector<YAML::Node> items;
    if (v.IsScalar()) {
      items.push_back(v);
    } else if (v.IsSequence()) {
      for (const auto& item : v)
        items.push_back(item);
    } else {
      error(v, "key 'include' must be a path or a list of paths");
      return;
    }
    for (const auto& item : items) {
      auto p = string(item, "include");
      if (!p) continue;
      const std::filesystem::path file = resolvePath(*p);
      std::error_code ec;
      const auto canonical = std::filesystem::weakly_canonical(file, ec);
      if (std::find(chain_.begin(), chain_.end(), canonical) != chain_.end()) {
        error(item, "include '" + *p + "' is circular");
        continue;
      }
      try {
        const LaunchDescription sub = parseFile(file, chain_);
        for (const auto& node : sub.nodes) {
          if (!full_names_.insert(node.fullName()).second) {
            error(item, "include '" + *p + "': duplicate node name '" + node.fullName() + "'");
          } else {
            desc.nodes.push_back(node);
          }
        }
      } catch (const LaunchError& e) {
        errors_.push_back(where(item.Mark()) + "in include '" + *p + "':");
        errors_.insert(errors_.end(), e.errors().begin(), e.errors().end());
      }
    }
  }

 public:
  static LaunchDescription parseFile(const std::filesystem::path& file,
                                     std::vector<std::filesystem::path>& chain) {
    auto text = files::readTextFile(file, files::kMaxLaunchFileBytes);
    if (!text) throw LaunchError(file.string() + ": launch file " + text.error().reason);
    std::filesystem::path dir = file.parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    const auto abs_dir = std::filesystem::absolute(dir, ec);
    const auto base_dir = ec ? dir : abs_dir;
    chain.push_back(std::filesystem::weakly_canonical(file, ec));
    Parser parser(file.string(), base_dir, chain);
    try {
      LaunchDescription d = parser.parse(text.value());
      chain.pop_back();
      return d;
    } catch (...) {
      chain.pop_back();
      throw;
    }
  }

 private:
  void parseNodes(const YAML::Node& list, LaunchDescription& desc) {
    if (!list.IsSequence()) {
      error(list, "key 'nodes' must be a list of node entries");
      return;
    }
    if (list.size() == 0) error(list, "'nodes' is empty");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node entry = list[i];
      const std::string ctx = "nodes[" + std::to_string(i) + "]";
      if (!entry.IsMap()) {
        error(entry, ctx + " must be a map with at least 'executable'");
        continue;
      }
      NodeDescription node;
      node.line = entry.Mark().is_null() ? 0 : entry.Mark().line + 1;
      bool have_exe = false;
      std::set<std::string> seen;
      for (const auto& kv : entry) {
        const std::string key = keyOf(kv.first, seen, ctx);
        const YAML::Node& v = kv.second;
        if (key.empty()) continue;
        if (key == "executable") {
          have_exe = true;
          if (auto s = string(v, key)) {
            node.executable = s->find('/') == std::string::npos ? *s : resolvePath(*s);
          }
        } else if (key == "name") {
          if (auto s = string(v, key)) {
            if (isPlainIdentifier(*s)) {
              node.name = *s;
            } else {
              error(v, "key 'name': '" + *s + "' may only contain letters, digits and '_'");
            }
          }
        } else if (key == "namespace") {
          if (!v.IsScalar()) {
            error(v, "key 'namespace' must be a string");
            continue;
          }
          std::string ns = v.Scalar();
          while (!ns.empty() && ns.back() == '/')
            ns.pop_back();
          if (!ns.empty() && ns.front() != '/') ns.insert(ns.begin(), '/');
          bool ok = true;
          std::size_t start = 1;
          while (!ns.empty() && start <= ns.size()) {
            const std::size_t end = std::min(ns.find('/', start), ns.size());
            ok = ok && isPlainIdentifier(std::string_view(ns).substr(start, end - start));
            start = end + 1;
          }
          if (ok) {
            node.ns = ns;
          } else {
            error(v, "key 'namespace': '" + v.Scalar() +
                         "' must be '/'-separated letters, digits and '_'");
          }
        } else if (key == "params_file") {
          if (auto s = string(v, key)) node.params_file = resolvePath(*s);
        } else if (key == "parameters") {
          if (!v.IsMap()) {
            error(v, "key 'parameters' must be a map of name: value");
            continue;
          }
          std::set<std::string> pseen;
          for (const auto& p : v) {
            const std::string pkey = keyOf(p.first, pseen, "parameters");
            if (!pkey.empty()) parameter(pkey, p.second, node);
          }
        } else if (key == "args") {
          if (!v.IsSequence()) {
            error(v, "key 'args' must be a list of strings");
            continue;
          }
          for (const auto& a : v) {
            if (a.IsScalar()) {
              node.args.push_back(a.Scalar());
            } else {
              error(a, "key 'args': every element must be a string");
            }
          }
        } else if (key == "env") {
          if (!v.IsMap()) {
            error(v, "key 'env' must be a map of VARIABLE: value");
            continue;
          }
          std::set<std::string> eseen;
          for (const auto& e : v) {
            const std::string var = keyOf(e.first, eseen, "env");
            if (var.empty()) continue;
            if (var.find('=') != std::string::npos) {
              error(e.first, "key 'env': variable name '" + var + "' contains '='");
            } else if (!e.second.IsScalar()) {
              error(e.second, "key 'env': value of '" + var + "' must be a string");
            } else {
              node.env.emplace_back(var, e.second.Scalar());
            }
          }
        } else if (key == "respawn") {
          if (auto b = boolean(v, key)) node.respawn = *b;
        } else if (key == "respawn_delay_s") {
          if (auto d = number(v, key)) {
            if (*d <= 0) {
              error(v, "key 'respawn_delay_s' must be > 0");
            } else {
              node.respawn_delay_s = *d;
            }
          }
        } else if (key == "required") {
          if (auto b = boolean(v, key)) node.required = *b;
        } else {
          error(kv.first, ctx + ": unknown key '" + key +
                              "' (expected executable, name, namespace, params_file, parameters, "
                              "args, env, respawn, respawn_delay_s, required)");
        }
      }
      if (!have_exe) {
        error(entry, ctx + ": missing required key 'executable'");
        continue;
      }
      if (node.executable.empty()) continue;
      if (node.name.empty()) {
        const std::string base = std::filesystem::path(node.executable).filename().string();
        if (isPlainIdentifier(base)) {
          node.name = base;
        } else {
          error(entry,
                ctx + ": no 'name' and executable name '" + base + "' is not a valid node name");
          continue;
        }
      }
      if (node.respawn && node.required) {
        error(entry, ctx + " ('" + node.name + "'): 'respawn' and 'required' exclude each other");
      }
      if (!full_names_.insert(node.fullName()).second) {
        error(entry, ctx + ": duplicate node name '" + node.fullName() + "'");
      }
      desc.nodes.push_back(std::move(node));
    }
  }

  std::string source_;
  std::filesystem::path base_dir_;
  std::vector<std::filesystem::path>& chain_;  // files being parsed, outermost first
  std::set<std::string> full_names_;
  std::vector<std::string> errors_;
};

}  // namespace

LaunchError::LaunchError(std::vector<std::string> errors)
    : std::runtime_error(joinLines(errors)), errors_(std::move(errors)) {}

std::string NodeDescription::fullName() const {
  return ns + "/" + name;
}

LaunchDescription parseLaunchFile(const std::filesystem::path& file) {
  std::vector<std::filesystem::path> chain;
  return Parser::parseFile(file, chain);
}

LaunchDescription parseLaunchString(std::string_view yaml, const std::string& source,
                                    const std::filesystem::path& base_dir) {
  std::vector<std::filesystem::path> chain;
  return Parser(source, base_dir, chain).parse(yaml);
}

void applyParameterOverride(LaunchDescription& description, std::string_view spec) {
  const auto assign = spec.find(":=");
  const auto colon = spec.find(':');
  if (assign == std::string_view::npos || colon == 0 || colon >= assign || colon + 1 == assign) {
    throw LaunchError("--param '" + std::string(spec) + "': expected NODE:KEY:=VALUE");
  }
  const std::string node_name(spec.substr(0, colon));
  const std::string key(spec.substr(colon + 1, assign - colon - 1));
  const std::string value(spec.substr(assign + 2));
  bool found = false;
  for (NodeDescription& node : description.nodes) {
    if (node.name != node_name && node.fullName() != node_name) continue;
    found = true;
    auto it = std::find_if(node.parameters.begin(), node.parameters.end(),
                           [&](const auto& p) { return p.first == key; });
    if (it != node.parameters.end()) {
      it->second = value;
    } else {
      node.parameters.emplace_back(key, value);
    }
  }
  if (!found) {
    throw LaunchError(description.source + ": --param '" + std::string(spec) + "': no node '" +
                      node_name + "'");
  }
}

std::vector<std::string> nodeArguments(const NodeDescription& node) {
  std::vector<std::string> argv = {"--name", node.name};
  if (!node.ns.empty()) {
    argv.push_back("--namespace");
    argv.push_back(node.ns);
  }
  if (!node.params_file.empty()) {
    argv.push_back("--params-file");
    argv.push_back(node.params_file);
  }
  for (const auto& [k, v] : node.parameters) {
    argv.push_back("--param");
    argv.push_back(k + ":=" + v);
  }
  argv.insert(argv.end(), node.args.begin(), node.args.end());
  return argv;
}

}  // namespace amr::launch
