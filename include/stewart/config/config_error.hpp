#pragma once
// Error raised while loading configuration (set-up only, never on the RT path).

#include <stdexcept>
#include <string>

namespace stewart {

/// A configuration problem, located: what() reads "file:line:col: key: message".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, const std::string& message);

  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }  ///< 1-based; 0 when unknown (e.g. file missing)
  const std::string& key() const noexcept { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace stewart
