// Helpers used by the generated readers (reflection_gen.cpp). Not a public API.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <dds/dds.h>

namespace amr::msg::detail {

class YamlReader {
 public:
  bool ok() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }

  void push(const char* field) { path_.emplace_back(field); }
  void pop() { path_.pop_back(); }

  bool checkKeys(const YAML::Node& n, std::initializer_list<const char*> known) {
    if (!n.IsMap()) {
      if (n.IsNull()) return false;
      fail("expected a map of fields");
      return false;
    }
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      bool found = false;
      for (const char* k : known)
        found = found || key == k;
      if (!found) {
        std::string list;
        for (const char* k : known)
          list += std::string(list.empty() ? "" : ", ") + k;
        fail("unknown field '" + key + "' (fields: " + list + ")");
      }
    }
    return true;
  }

  template <class T>
  void readValue(const YAML::Node& n, T& out) {
    if (!n.IsScalar()) {
      fail("expected a scalar");
      return;
    }
    const std::string& text = n.Scalar();
    if constexpr (std::is_same_v<T, bool>) {
      if (text == "true" || text == "True") {
        out = true;
      } else if (text == "false" || text == "False") {
        out = false;
      } else {
        fail("expected true or false, got '" + text + "'");
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      try {
        std::size_t used = 0;
        const double v = parseReal(text, used);
        if (used != text.size()) throw std::invalid_argument(text);
        if (std::isfinite(v) && std::abs(v) > static_cast<double>(std::numeric_limits<T>::max())) {
          throw std::out_of_range(text);
        }
        out = static_cast<T>(v);
      } catch (const std::out_of_range&) {
        fail("value " + text + " out of range for this field");
      } catch (const std::exception&) {
        fail("expected a number, got '" + text + "'");
      }
    } else {
      try {
        std::size_t used = 0;
        const long long v = std::stoll(text, &used, 0);
        if (used != text.size()) throw std::invalid_argument(text);
        if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
            (v > 0 && static_cast<unsigned long long>(v) >
                          static_cast<unsigned long long>(std::numeric_limits<T>::max()))) {
          fail("value " + text + " out of range for this field");
          return;
        }
        out = static_cast<T>(v);
      } catch (const std::exception&) {
        fail("expected an integer, got '" + text + "'");
      }
    }
  }

  void readString(const YAML::Node& n, char*& out) {
    if (!n.IsScalar()) {
      fail("expected a string");
      return;
    }
    dds_string_free(out);
    out = dds_string_dup(n.Scalar().c_str());
  }

  template <class T, std::size_t N>
  void readArray(const YAML::Node& n, T (&out)[N], std::size_t count) {
    if (!n.IsSequence() || n.size() != count) {
      fail("expected a list of " + std::to_string(count) + " values");
      return;
    }
    for (std::size_t i = 0; i < count; ++i)
      readValue(n[i], out[i]);
  }

  template <class Seq>
  void readValueSeq(const YAML::Node& n, Seq& seq) {
    using T = std::remove_pointer_t<decltype(seq._buffer)>;
    if (!allocSeq<T>(n, seq)) return;
    for (std::size_t i = 0; i < n.size(); ++i)
      readValue(n[i], seq._buffer[i]);
  }

  template <class Seq>
  void readStringSeq(const YAML::Node& n, Seq& seq) {
    if (!allocSeq<char*>(n, seq)) return;
    for (std::size_t i = 0; i < n.size(); ++i)
      readString(n[i], seq._buffer[i]);
  }

  template <class Seq, class Fn>
  void readStructSeq(const YAML::Node& n, Seq& seq, Fn&& read_one) {
    using T = std::remove_pointer_t<decltype(seq._buffer)>;
    if (!allocSeq<T>(n, seq)) return;
    for (std::size_t i = 0; i < n.size(); ++i)
      read_one(n[i], seq._buffer[i]);
  }

  void fail(const std::string& what) {
    std::string where;
    for (const auto& p : path_)
      where += (where.empty() ? "" : ".") + p;
    errors_.push_back((where.empty() ? std::string("message") : "field '" + where + "'") + ": " +
                      what);
  }

 private:
  static double parseReal(const std::string& text, std::size_t& used) {
    if (text == ".inf" || text == "inf" || text == "+.inf") {
      used = text.size();
      return std::numeric_limits<double>::infinity();
    }
    if (text == "-.inf" || text == "-inf") {
      used = text.size();
      return -std::numeric_limits<double>::infinity();
    }
    if (text == ".nan" || text == "nan") {
      used = text.size();
      return std::numeric_limits<double>::quiet_NaN();
    }
    // strtod, not stod: stod throws on a subnormal result (5e-324), which is a valid double.
    // Overflow (1e999) is reported as out of range by the caller.
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str()) throw std::invalid_argument(text);
    used = static_cast<std::size_t>(end - text.c_str());
    if (errno == ERANGE && std::isinf(v)) throw std::out_of_range(text);
    return v;
  }

  template <class T, class Seq>
  bool allocSeq(const YAML::Node& n, Seq& seq) {
    if (!n.IsSequence()) {
      fail("expected a list");
      return false;
    }
    if (seq._release && seq._buffer != nullptr) {
      // Replace an earlier value of the same field (free its contents first).
      return fail("field given twice"), false;
    }
    const auto count = static_cast<uint32_t>(n.size());
    seq._buffer = count ? static_cast<T*>(dds_alloc(count * sizeof(T))) : nullptr;
    if (count) std::memset(static_cast<void*>(seq._buffer), 0, count * sizeof(T));
    seq._length = count;
    seq._maximum = count;
    seq._release = true;
    return true;
  }

  std::vector<std::string> path_;
  std::vector<std::string> errors_;
};

}  // namespace amr::msg::detail
