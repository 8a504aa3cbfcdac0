#include "amr/runtime/names.hpp"

#include <cctype>
#include <stdexcept>

namespace amr {

namespace {

bool validToken(std::string_view t) {
  if (t.empty() || std::isdigit(static_cast<unsigned char>(t.front()))) return false;
  for (char c : t) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

}  // namespace

bool isValidName(std::string_view name) {
  if (name.empty()) return false;
  if (name == "/") return true;
  std::size_t pos = 0;
  if (name.front() == '/') pos = 1;
  if (name.back() == '/') return false;
  bool first = true;
  while (pos <= name.size()) {
    const std::size_t next = name.find('/', pos);
    const std::string_view tok =
        name.substr(pos, next == std::string_view::npos ? std::string_view::npos : next - pos);
    if (!(first && tok == "~" && name.front() != '/') && !validToken(tok)) return false;
    first = false;
    if (next == std::string_view::npos) break;
    pos = next + 1;
  }
  return true;
}

std::string normalizeNamespace(std::string_view ns) {
  std::string out(ns);
  if (out.empty() || out == "/") return "/";
  if (out.front() != '/') out.insert(out.begin(), '/');
  while (out.size() > 1 && out.back() == '/')
    out.pop_back();
  if (!isValidName(out)) throw InvalidNameError("invalid namespace '" + std::string(ns) + "'");
  return out;
}

std::string resolveTopicName(std::string_view name, std::string_view node_namespace,
                             std::string_view node_name,
                             const std::map<std::string, std::string>& remaps) {
  if (!isValidName(name) || name == "/") {
    throw InvalidNameError("invalid topic name '" + std::string(name) + "'");
  }
  const std::string ns = normalizeNamespace(node_namespace);
  const std::string prefix = ns == "/" ? "" : ns;
  std::string resolved;
  if (name.front() == '/') {
    resolved = std::string(name);
  } else if (name == "~" || name.starts_with("~/")) {
    resolved = prefix + "/" + std::string(node_name) + std::string(name.substr(1));
  } else {
    resolved = prefix + "/" + std::string(name);
  }
  if (const auto it = remaps.find(resolved); it != remaps.end()) return it->second;
  return resolved;
}

std::string toDdsTopicName(std::string_view ros_name) {
  return "rt" + std::string(ros_name.front() == '/' ? ros_name : "/" + std::string(ros_name));
}

std::optional<std::string> fromDdsTopicName(std::string_view dds_name) {
  if (!dds_name.starts_with("rt/")) return std::nullopt;
  return std::string(dds_name.substr(2));
}

std::string rosTypeName(std::string_view dds) {
  // pkg::msg::dds_::Name_
  const std::size_t a = dds.find("::msg::dds_::");
  if (a == std::string_view::npos || !dds.ends_with("_")) return std::string(dds);
  const std::string_view pkg = dds.substr(0, a);
  const std::string_view name = dds.substr(a + 13, dds.size() - a - 14);
  return std::string(pkg) + "/msg/" + std::string(name);
}

}  // namespace amr
