// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/config/config_node.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace stewart {

namespace {
std::string describe(const std::string& file, int line, const std::string& key, const std::string& msg) {
  std::string where = line > 0 ? fmt::format("{}:{}", file, line) : file;
  return key.empty() ? fmt::format("{}: {}", where, msg) : fmt::format("{}: {}: {}", where, key, msg);
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, const std::string& message)
    : std::runtime_error(describe(file, line, key, message)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

ConfigNode ConfigNode::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "", "cannot open config file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

ConfigNode ConfigNode::load_named_file(const std::string& path) const {
  // The error_code overloads: the throwing ones raise filesystem_error for names the OS refuses.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw error(fmt::format("cannot access '{}': {}", path, ec.message()));
  }
  if (!std::filesystem::exists(status)) throw error(fmt::format("file '{}' does not exist", path));
  if (!std::filesystem::is_regular_file(status)) throw error(fmt::format("'{}' is not a regular file", path));
  std::ifstream in(path);
  if (!in) throw error(fmt::format("cannot open '{}' for reading", path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw error(fmt::format("error reading '{}'", path));
  return parse(buffer.str(), path);
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    return ConfigNode(root, name, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
}

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string key_path)
    : node_(std::move(node)), file_(std::move(file)), key_path_(std::move(key_path)) {}

int ConfigNode::line() const noexcept {
  const YAML::Mark mark = node_.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

ConfigError ConfigNode::error(const std::string& message) const {
  return ConfigError(file_, line(), key_path_, message);
}

ConfigError ConfigNode::error_at(const std::string& key, const std::string& message) const {
  if (auto child = find(key)) return child->error(message);
  return ConfigError(file_, line(), child_path(key_path_, key), message);
}

bool ConfigNode::is_map() const { return node_.IsMap(); }
bool ConfigNode::is_sequence() const { return node_.IsSequence(); }
std::size_t ConfigNode::size() const { return node_.size(); }

bool ConfigNode::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

ConfigNode& ConfigNode::operator=(const ConfigNode& other) {
  if (this != &other) {
    node_.reset(other.node_);
    file_ = other.file_;
    key_path_ = other.key_path_;
  }
  return *this;
}

std::optional<ConfigNode> ConfigNode::find(const std::string& key) const {
  if (!node_.IsMap()) return std::nullopt;
  YAML::Node child = node_[key];
  if (!child.IsDefined()) return std::nullopt;
  return ConfigNode(child, file_, child_path(key_path_, key));
}

ConfigNode ConfigNode::at(const std::string& key) const {
  if (!node_.IsMap()) throw error("expected a map with key '" + key + "'");
  if (auto child = find(key)) return *child;
  throw ConfigError(file_, line(), child_path(key_path_, key), "missing required key");
}

ConfigNode ConfigNode::at(std::size_t index) const {
  if (!node_.IsSequence()) throw error("expected a sequence");
  if (index >= node_.size()) throw error(fmt::format("expected at least {} elements", index + 1));
  return ConfigNode(node_[index], file_, fmt::format("{}[{}]", key_path_, index));
}

double ConfigNode::as_double() const {
  if (!node_.IsScalar()) throw error("expected a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node_, value)) {
    throw error(fmt::format("expected a number, got '{}'", node_.Scalar()));
  }
  if (!std::isfinite(value)) throw error(fmt::format("expected a finite number, got '{}'", node_.Scalar()));
  return value;
}

int ConfigNode::as_int() const {
  if (!node_.IsScalar()) throw error("expected an integer");
  long long value = 0;
  if (!YAML::convert<long long>::decode(node_, value) || value < std::numeric_limits<int>::min() ||
      value > std::numeric_limits<int>::max()) {
    throw error(fmt::format("expected an integer, got '{}'", node_.Scalar()));
  }
  return static_cast<int>(value);
}

bool ConfigNode::as_bool() const {
  bool value = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value)) {
    throw error(fmt::format("expected true or false, got '{}'", node_.IsScalar() ? node_.Scalar() : "?"));
  }
  return value;
}

std::string ConfigNode::as_string() const {
  if (!node_.IsScalar()) throw error("expected a string");
  return node_.Scalar();
}

double ConfigNode::get_double(const std::string& key, double fallback) const {
  auto child = find(key);
  return child ? child->as_double() : fallback;
}
int ConfigNode::get_int(const std::string& key, int fallback) const {
  auto child = find(key);
  return child ? child->as_int() : fallback;
}
bool ConfigNode::get_bool(const std::string& key, bool fallback) const {
  auto child = find(key);
  return child ? child->as_bool() : fallback;
}
std::string ConfigNode::get_string(const std::string& key, const std::string& fallback) const {
  auto child = find(key);
  return child ? child->as_string() : fallback;
}

std::vector<double> ConfigNode::as_doubles(std::size_t n) const {
  if (!node_.IsSequence()) throw error(n ? fmt::format("expected a list of {} numbers", n) : "expected a list of numbers");
  if (n != 0 && node_.size() != n) {
    throw error(fmt::format("expected a list of {} numbers, got {}", n, node_.size()));
  }
  std::vector<double> values;
  values.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) values.push_back(at(i).as_double());
  return values;
}

double ConfigNode::get_double_in(const std::string& key, double lo, double hi) const {
  const ConfigNode child = at(key);
  const double v = child.as_double();
  if (v < lo || v > hi) throw child.error(fmt::format("value {} outside the allowed range [{}, {}]", v, lo, hi));
  return v;
}

double ConfigNode::get_double_in(const std::string& key, double lo, double hi, double fallback) const {
  return has(key) ? get_double_in(key, lo, hi) : fallback;
}

double ConfigNode::get_positive(const std::string& key) const {
  const ConfigNode child = at(key);
  const double v = child.as_double();
  if (!(v > 0.0)) throw child.error(fmt::format("must be > 0, got {}", v));
  return v;
}

double ConfigNode::get_positive(const std::string& key, double fallback) const {
  return has(key) ? get_positive(key) : fallback;
}

void ConfigNode::expect_only(std::initializer_list<const char*> allowed) const {
  if (!node_.IsMap()) throw error("expected a map");
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) {  // e.g. "[a]: 1" or "{a: 1}: 2" (found by tests/fuzz/fuzz_config_loader)
      const YAML::Mark mark = it->first.Mark();
      throw ConfigError(file_, mark.line >= 0 ? mark.line + 1 : line(), key_path_, "a map key must be a plain name");
    }
    const std::string key = it->first.as<std::string>();
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const YAML::Mark mark = it->first.Mark();
      throw ConfigError(file_, mark.line >= 0 ? mark.line + 1 : line(), child_path(key_path_, key),
                        "unknown key (allowed: " + list + ")");
    }
  }
}

}  // namespace stewart
