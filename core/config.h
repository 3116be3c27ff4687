// Config: a generic layer over YAML experiment files. It knows no schema; consumers ask for keys by dotted path
// ("solver.lr") and say the type, default, range or choices they accept.
//   - load(file) resolves `base: other.yaml` (relative to the including file; chains; cycles are an error) and
//     deep-merges maps, the including file overriding its base; then `--set a.b.c=value` overrides apply (value
//     parsed as YAML: scalar, list, or a map that is merged into the existing one).
//   - Every value remembers where it came from (file:line, or the --set argument), and every error names the key
//     and that place: `configs/x.yaml:12: solver.lr: expected a number, got "fast"`.
//   - Reading marks keys used; check_unused() then lists every key nobody read (typos, stale keys).
//   - resolved_yaml() is the merged config plus the defaults consumers used: written beside each run's outputs,
//     it reproduces the run when loaded again.
// Keys may themselves contain dots (lr_mult: {backbone.conv1: 0}): a path is matched against existing keys,
// longest key first, so "solver.lr_mult.backbone.conv1" finds it. Getters record use (and defaults) and are
// therefore non-const.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace affctx {

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

struct ConfigNode;

class Config {
 public:
  Config();
  ~Config();
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;

  // Reads `file` (and its bases), then applies each "key=value" override in order. Throws ConfigError for a
  // missing or malformed file (with file:line), a base cycle, or a bad override.
  static Config load(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
  // Parses YAML text; `source` names it in messages. A `base:` key is resolved relative to the current directory.
  static Config parse(const std::string& yaml_text, const std::string& source);

  // Applies one "a.b.c=value" override.
  void set(const std::string& assignment);

  // Supported T: bool, int, int64_t, double, std::string, std::vector<int>, std::vector<double>,
  // std::vector<std::string>. Without a fallback the key is required; with one, a missing (or null) key takes the
  // fallback, which is recorded so resolved_yaml() shows it.
  template <typename T>
  T get(const std::string& key);
  template <typename T>
  T get(const std::string& key, const T& fallback);
  // Numeric value in [min, max] (fallback included).
  template <typename T>
  T get(const std::string& key, const T& fallback, const T& min, const T& max);
  // Value that must be one of `choices` (for std::string, and numbers that take a few values).
  template <typename T>
  T get(const std::string& key, const T& fallback, const std::vector<T>& choices);

  bool has(const std::string& key) const;
  // Keys of the map at `key` (empty if it is missing), in file order; the map itself counts as read.
  std::vector<std::string> subkeys(const std::string& key);
  // "file:line" (or "--set k=v", or "default") of the value at `key`; "" if missing.
  std::string origin(const std::string& key) const;

  // Throws ConfigError listing every key that was never read, each with its file:line.
  void check_unused() const;
  // The resolved configuration (merged values and used defaults) as YAML text.
  std::string resolved_yaml() const;

 private:
  std::unique_ptr<ConfigNode> root_;
};

}  // namespace affctx
