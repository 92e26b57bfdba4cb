// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// A YAML node that remembers where it came from, so that every error names file:line:key.
// Set-up only: allocates and throws ConfigError. Modules parse their own section from a ConfigNode
// and reject keys they do not know (a typo in a rig config must not be silently ignored).

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "stewart/config/config_error.hpp"

namespace stewart {

class ConfigNode {
 public:
  /// Loads a YAML file. Throws ConfigError (line 0) when it cannot be read, or at the parse error.
  static ConfigNode load_file(const std::string& path);
  /// Parses YAML text; `name` stands in for the file name in errors.
  static ConfigNode parse(const std::string& text, const std::string& name = "<string>");
  /// Loads the YAML file at `path`, which this node's value names (e.g. `rig:`): a file that does not
  /// exist, is not a regular file or cannot be read (including a name the file system refuses, such
  /// as one that is too long) is a ConfigError at this node, naming the key; errors inside the file
  /// name the file's own lines.
  ConfigNode load_named_file(const std::string& path) const;

  ConfigNode(YAML::Node node, std::string file, std::string key_path);
  ConfigNode(const ConfigNode&) = default;
  /// Makes this handle refer to `other`'s node. (YAML::Node's own assignment writes `other`'s value
  /// into the node this one refers to, inside its document: `node = node.at("a")` would replace the
  /// whole document by its section `a`.)
  ConfigNode& operator=(const ConfigNode& other);

  const std::string& file() const noexcept { return file_; }
  /// Dotted key path from the document root, e.g. "limits.velocity" or "hal.nodes[2]".
  const std::string& key_path() const noexcept { return key_path_; }
  int line() const noexcept;  ///< 1-based line of this node, 0 when unknown
  /// file, line and key path of this node, for errors found after loading.
  ConfigLocation location() const { return {file_, line(), key_path_}; }

  bool has(const std::string& key) const;
  bool is_map() const;
  bool is_sequence() const;
  std::size_t size() const;

  /// Child of a map; throws "missing key" when absent.
  ConfigNode at(const std::string& key) const;
  /// Child of a map, or nullopt when absent.
  std::optional<ConfigNode> find(const std::string& key) const;
  /// Element of a sequence.
  ConfigNode at(std::size_t index) const;

  /// Scalar conversions; each throws ConfigError naming this node when the type is wrong.
  double as_double() const;  ///< also rejects NaN and infinity
  int as_int() const;
  bool as_bool() const;
  std::string as_string() const;

  /// Shorthands: required child of a map, converted.
  double get_double(const std::string& key) const { return at(key).as_double(); }
  int get_int(const std::string& key) const { return at(key).as_int(); }
  bool get_bool(const std::string& key) const { return at(key).as_bool(); }
  std::string get_string(const std::string& key) const { return at(key).as_string(); }

  /// Optional child with a default.
  double get_double(const std::string& key, double fallback) const;
  int get_int(const std::string& key, int fallback) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;

  /// A sequence of exactly `n` numbers (n = 0: any length).
  std::vector<double> as_doubles(std::size_t n = 0) const;

  /// Double in [lo, hi]; the message names the range.
  double get_double_in(const std::string& key, double lo, double hi) const;
  double get_double_in(const std::string& key, double lo, double hi, double fallback) const;
  /// Strictly positive double.
  double get_positive(const std::string& key) const;
  double get_positive(const std::string& key, double fallback) const;

  /// Throws ConfigError on the first key of this map not in `allowed` ("unknown key ... (allowed: ...)").
  void expect_only(std::initializer_list<const char*> allowed) const;

  /// Builds the error for this node (or for its child `key`) without throwing it.
  ConfigError error(const std::string& message) const;
  ConfigError error_at(const std::string& key, const std::string& message) const;

  const YAML::Node& yaml() const noexcept { return node_; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string key_path_;
};

}  // namespace stewart
