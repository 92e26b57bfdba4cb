// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Error raised while loading configuration (set-up only, never on the RT path).

#include <stdexcept>
#include <string>

namespace stewart {

/// Where a config value came from, so that checks made after loading (the rated region lies inside the
/// total-orientation workspace, the socket can be bound) can still name file:line:key.
struct ConfigLocation {
  std::string file;
  int line = 0;  ///< 1-based; 0 when unknown
  std::string key;
};

/// A configuration problem, located: what() reads "file:line: key: message" (no
/// line when unknown, no key for a whole-document error).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, const std::string& message);
  ConfigError(const ConfigLocation& where, const std::string& message)
      : ConfigError(where.file, where.line, where.key, message) {}

  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }  ///< 1-based; 0 when unknown (e.g. file missing)
  const std::string& key() const noexcept { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace stewart
