#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

namespace affctx {

// One value of the resolved tree with the place it came from. Maps keep file order.
struct ConfigNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  std::string scalar;
  std::vector<ConfigNode> items;    // Sequence
  std::vector<std::string> keys;    // Map, parallel to values
  std::vector<ConfigNode> values;
  std::string origin;               // "file:line", "--set k=v" or "default"
  bool used = false;

  ConfigNode* child(const std::string& key) {
    auto it = std::find(keys.begin(), keys.end(), key);
    return it == keys.end() ? nullptr : &values[static_cast<size_t>(it - keys.begin())];
  }
  ConfigNode& add(const std::string& key, ConfigNode node) {
    keys.push_back(key);
    values.push_back(std::move(node));
    return values.back();
  }
};

namespace {

using Kind = ConfigNode::Kind;

std::string describe(const ConfigNode& node) {
  switch (node.kind) {
    case Kind::Null: return "nothing";
    case Kind::Scalar: return "\"" + node.scalar + "\"";
    case Kind::Sequence: return "a list";
    case Kind::Map: return "a map";
  }
  return "?";
}

[[noreturn]] void fail_at(const ConfigNode& node, const std::string& key, const std::string& message) {
  throw ConfigError(node.origin + ": " + key + ": " + message);
}

// ---- reading YAML ----

ConfigNode from_yaml(const YAML::Node& yaml, const std::string& file, int line_hint) {
  ConfigNode node;
  const int line = yaml.Mark().line >= 0 ? yaml.Mark().line + 1 : line_hint;
  node.origin = file + ":" + std::to_string(line);
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: node.kind = Kind::Null; break;
    case YAML::NodeType::Scalar:
      node.kind = Kind::Scalar;
      node.scalar = yaml.Scalar();
      break;
    case YAML::NodeType::Sequence:
      node.kind = Kind::Sequence;
      for (const YAML::Node& item : yaml) node.items.push_back(from_yaml(item, file, line));
      break;
    case YAML::NodeType::Map:
      node.kind = Kind::Map;
      for (const auto& entry : yaml) {
        const int key_line = entry.first.Mark().line >= 0 ? entry.first.Mark().line + 1 : line;
        if (!entry.first.IsScalar())
          throw ConfigError(file + ":" + std::to_string(key_line) + ": map keys must be plain names");
        const std::string key = entry.first.Scalar();
        if (node.child(key))
          throw ConfigError(file + ":" + std::to_string(key_line) + ": duplicate key '" + key + "'");
        ConfigNode value = from_yaml(entry.second, file, key_line);
        // A map entry is reported at its key's line, which is where a reader looks for it.
        value.origin = file + ":" + std::to_string(key_line);
        node.add(key, std::move(value));
      }
      break;
  }
  return node;
}

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 1;
    throw ConfigError(source + ":" + std::to_string(line) + ": malformed YAML: " + e.msg);
  }
}

// The including file's values override its base's; maps merge key by key, anything else is replaced whole.
void merge_into(ConfigNode& base, ConfigNode over) {
  if (base.kind == Kind::Map && over.kind == Kind::Map) {
    for (size_t i = 0; i < over.keys.size(); ++i) {
      if (ConfigNode* existing = base.child(over.keys[i])) {
        merge_into(*existing, std::move(over.values[i]));
      } else {
        base.add(over.keys[i], std::move(over.values[i]));
      }
    }
    return;
  }
  base = std::move(over);
}

ConfigNode document_from_text(const std::string& text, const std::string& source) {
  YAML::Node yaml = parse_yaml(text, source);
  if (yaml.IsNull() || !yaml.IsDefined()) {
    ConfigNode empty;
    empty.kind = Kind::Map;
    empty.origin = source + ":1";
    return empty;
  }
  if (!yaml.IsMap()) throw ConfigError(source + ":1: expected a map of keys at the top level");
  return from_yaml(yaml, source, 1);
}

ConfigNode resolve_bases(ConfigNode document, const std::filesystem::path& folder,
                         std::vector<std::filesystem::path>& chain);

ConfigNode load_document(const std::filesystem::path& path, const std::string& included_from,
                         std::vector<std::filesystem::path>& chain) {
  namespace fs = std::filesystem;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(path));
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
    std::string cycle;
    for (const fs::path& p : chain) cycle += p.filename().string() + " -> ";
    throw ConfigError(included_from + ": base cycle: " + cycle + canonical.filename().string());
  }
  const std::string source = path.lexically_normal().string();
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path)) {
    if (included_from.empty()) throw ConfigError(source + ": config file not found");
    throw ConfigError(included_from + ": base file not found: " + source);
  }
  std::stringstream text;
  text << in.rdbuf();
  chain.push_back(canonical);
  ConfigNode resolved = resolve_bases(document_from_text(text.str(), source), path.parent_path(), chain);
  chain.pop_back();
  return resolved;
}

ConfigNode resolve_bases(ConfigNode document, const std::filesystem::path& folder,
                         std::vector<std::filesystem::path>& chain) {
  auto it = std::find(document.keys.begin(), document.keys.end(), "base");
  if (it == document.keys.end()) return document;
  const size_t index = static_cast<size_t>(it - document.keys.begin());
  const ConfigNode base_entry = document.values[index];
  if (base_entry.kind != Kind::Scalar) fail_at(base_entry, "base", "expected a file name, got " + describe(base_entry));
  document.keys.erase(document.keys.begin() + static_cast<std::ptrdiff_t>(index));
  document.values.erase(document.values.begin() + static_cast<std::ptrdiff_t>(index));
  ConfigNode merged = load_document(folder / base_entry.scalar, base_entry.origin, chain);
  merge_into(merged, std::move(document));
  return merged;
}

// ---- paths ----

// Finds `path` under `node`, trying the longest matching key first so keys with dots in them are found.
ConfigNode* find_path(ConfigNode& node, const std::string& path) {
  if (node.kind != Kind::Map) return nullptr;
  if (ConfigNode* exact = node.child(path)) return exact;
  std::vector<size_t> order(node.keys.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return node.keys[a].size() > node.keys[b].size(); });
  for (size_t i : order) {
    const std::string& key = node.keys[i];
    if (path.size() > key.size() && path.compare(0, key.size(), key) == 0 && path[key.size()] == '.') {
      if (ConfigNode* found = find_path(node.values[i], path.substr(key.size() + 1))) return found;
    }
  }
  return nullptr;
}

// The deepest existing non-map value on the way to `path` (it blocks the path), or nullptr.
const ConfigNode* find_blocker(ConfigNode& node, const std::string& path, std::string& blocker_key,
                               const std::string& prefix = "") {
  for (size_t i = 0; i < node.keys.size(); ++i) {
    const std::string& key = node.keys[i];
    if (path.size() > key.size() && path.compare(0, key.size(), key) == 0 && path[key.size()] == '.') {
      ConfigNode& value = node.values[i];
      if (value.kind == Kind::Map) {
        if (const ConfigNode* b = find_blocker(value, path.substr(key.size() + 1), blocker_key, prefix + key + "."))
          return b;
      } else if (value.kind != Kind::Null) {
        blocker_key = prefix + key;
        return &value;
      }
    }
  }
  return nullptr;
}

// Returns the node at `path`, creating maps (split at dots) for the part that does not exist yet. Null values on
// the way become maps; any other value on the way is an error.
ConfigNode& ensure_path(ConfigNode& root, const std::string& path, const std::string& origin) {
  if (ConfigNode* found = find_path(root, path)) return *found;
  std::string blocker_key;
  if (const ConfigNode* blocker = find_blocker(root, path, blocker_key))
    throw ConfigError(origin + ": " + path + ": " + blocker_key + " (" + blocker->origin + ") is " +
                      describe(*blocker) + ", not a map");
  ConfigNode* node = &root;
  std::string rest = path;
  while (true) {
    if (node->kind == Kind::Null) node->kind = Kind::Map;
    // Descend through the longest existing key that prefixes the rest.
    ConfigNode* next = nullptr;
    size_t consumed = 0;
    for (size_t i = 0; i < node->keys.size(); ++i) {
      const std::string& key = node->keys[i];
      if (rest.size() > key.size() && rest.compare(0, key.size(), key) == 0 && rest[key.size()] == '.' &&
          key.size() > consumed && (node->values[i].kind == Kind::Map || node->values[i].kind == Kind::Null)) {
        next = &node->values[i];
        consumed = key.size();
      }
    }
    if (next) {
      node = next;
      rest = rest.substr(consumed + 1);
      continue;
    }
    const size_t dot = rest.find('.');
    ConfigNode fresh;
    fresh.origin = origin;
    ConfigNode& added = node->add(rest.substr(0, dot), std::move(fresh));
    if (dot == std::string::npos) return added;
    node = &added;
    rest = rest.substr(dot + 1);
  }
}

void mark_used(ConfigNode& node) {
  node.used = true;
  for (ConfigNode& item : node.items) mark_used(item);
  for (ConfigNode& value : node.values) mark_used(value);
}

void set_origin(ConfigNode& node, const std::string& origin) {
  node.origin = origin;
  for (ConfigNode& item : node.items) set_origin(item, origin);
  for (ConfigNode& value : node.values) set_origin(value, origin);
}

// ---- typed values ----

std::string format_double(double value) {
  // Shortest text that reads back as the same double.
  for (int precision : {15, 16, 17}) {
    std::ostringstream out;
    out << std::setprecision(precision) << value;
    if (std::stod(out.str()) == value || precision == 17) return out.str();
  }
  return std::to_string(value);
}

template <typename T>
struct Scalar;

template <>
struct Scalar<bool> {
  static constexpr const char* kind = "true or false";
  static constexpr const char* plural = "true/false values";
  static std::string format(bool v) { return v ? "true" : "false"; }
};
template <>
struct Scalar<int> {
  static constexpr const char* kind = "an integer";
  static constexpr const char* plural = "integers";
  static std::string format(int v) { return std::to_string(v); }
};
template <>
struct Scalar<int64_t> {
  static constexpr const char* kind = "an integer";
  static constexpr const char* plural = "integers";
  static std::string format(int64_t v) { return std::to_string(v); }
};
template <>
struct Scalar<double> {
  static constexpr const char* kind = "a number";
  static constexpr const char* plural = "numbers";
  static std::string format(double v) { return format_double(v); }
};
template <>
struct Scalar<std::string> {
  static constexpr const char* kind = "a string";
  static constexpr const char* plural = "strings";
  static std::string format(const std::string& v) { return v; }
};

template <typename T>
T parse_scalar(const ConfigNode& node, const std::string& key) {
  if (node.kind != Kind::Scalar) fail_at(node, key, std::string("expected ") + Scalar<T>::kind + ", got " + describe(node));
  if constexpr (std::is_same<T, std::string>::value) {
    return node.scalar;
  } else {
    T value{};
    // yaml-cpp's own conversions: the same rules (1e-3, .inf, yes/no) as any YAML reader.
    if (!YAML::convert<T>::decode(YAML::Node(node.scalar), value))
      fail_at(node, key, std::string("expected ") + Scalar<T>::kind + ", got " + describe(node));
    if constexpr (std::is_floating_point<T>::value) {
      if (std::isnan(value)) fail_at(node, key, std::string("expected a number, got ") + describe(node));
    }
    return value;
  }
}

template <typename T>
struct Value {
  static T parse(const ConfigNode& node, const std::string& key) { return parse_scalar<T>(node, key); }
  static ConfigNode make(const T& value) {
    ConfigNode node;
    node.kind = Kind::Scalar;
    node.scalar = Scalar<T>::format(value);
    return node;
  }
  static std::string show(const T& value) { return Scalar<T>::format(value); }
};

template <typename E>
struct Value<std::vector<E>> {
  static std::vector<E> parse(const ConfigNode& node, const std::string& key) {
    if (node.kind != Kind::Sequence)
      fail_at(node, key, std::string("expected a list of ") + Scalar<E>::plural + ", got " + describe(node));
    std::vector<E> out;
    for (size_t i = 0; i < node.items.size(); ++i)
      out.push_back(parse_scalar<E>(node.items[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
  static ConfigNode make(const std::vector<E>& values) {
    ConfigNode node;
    node.kind = Kind::Sequence;
    for (const E& v : values) node.items.push_back(Value<E>::make(v));
    return node;
  }
  static std::string show(const std::vector<E>& values) {
    std::string out = "[";
    for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + Scalar<E>::format(values[i]);
    return out + "]";
  }
};

// Reads `key`; a missing or null value takes `fallback` (recorded in the tree) or, without one, is an error.
// `problem` returns "" for an acceptable value, else what is wrong with it.
template <typename T>
T read_value(ConfigNode& root, const std::string& key, const T* fallback,
             const std::function<std::string(const T&)>& problem) {
  ConfigNode* node = find_path(root, key);
  if (!node || node->kind == Kind::Null) {
    if (!fallback) {
      if (node) fail_at(*node, key, "a value is required");
      std::string blocker_key;
      if (const ConfigNode* blocker = find_blocker(root, key, blocker_key))
        fail_at(*blocker, blocker_key, "is " + describe(*blocker) + ", but " + key + " needs it to be a map");
      throw ConfigError(root.origin + ": " + key + ": required key is missing");
    }
    ConfigNode& target = ensure_path(root, key, "default");
    const std::string origin = target.origin;
    target = Value<T>::make(*fallback);
    set_origin(target, node ? origin : "default");
    node = &target;
  }
  T value = Value<T>::parse(*node, key);
  if (problem) {
    const std::string message = problem(value);
    if (!message.empty()) fail_at(*node, key, message);
  }
  mark_used(*node);
  return value;
}

void collect_unused(const ConfigNode& node, const std::string& path, std::vector<std::string>& out) {
  if (node.kind == Kind::Map && !node.keys.empty()) {
    for (size_t i = 0; i < node.keys.size(); ++i)
      collect_unused(node.values[i], path.empty() ? node.keys[i] : path + "." + node.keys[i], out);
    return;
  }
  if (!node.used) out.push_back(node.origin + ": " + path);
}

void emit(YAML::Emitter& out, const ConfigNode& node) {
  switch (node.kind) {
    case Kind::Null: out << YAML::Null; break;
    case Kind::Scalar: out << node.scalar; break;
    case Kind::Sequence:
      out << YAML::Flow << YAML::BeginSeq;
      for (const ConfigNode& item : node.items) emit(out, item);
      out << YAML::EndSeq;
      break;
    case Kind::Map:
      out << YAML::BeginMap;
      for (size_t i = 0; i < node.keys.size(); ++i) {
        out << YAML::Key << node.keys[i] << YAML::Value;
        emit(out, node.values[i]);
      }
      out << YAML::EndMap;
      break;
  }
}

}  // namespace

Config::Config() : root_(std::make_unique<ConfigNode>()) {
  root_->kind = Kind::Map;
  root_->origin = "(empty config)";
}
Config::~Config() = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;

Config Config::load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  Config config;
  std::vector<std::filesystem::path> chain;
  *config.root_ = load_document(file, "", chain);
  config.root_->origin = file.lexically_normal().string();
  for (const std::string& assignment : overrides) config.set(assignment);
  return config;
}

Config Config::parse(const std::string& yaml_text, const std::string& source) {
  Config config;
  std::vector<std::filesystem::path> chain;
  *config.root_ = resolve_bases(document_from_text(yaml_text, source), std::filesystem::path("."), chain);
  config.root_->origin = source;
  return config;
}

void Config::set(const std::string& assignment) {
  const std::string origin = "--set " + assignment;
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    throw ConfigError(origin + ": expected key=value (for example solver.lr=0.0005)");
  const std::string key = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  ConfigNode value;
  if (text.empty()) {
    value.kind = Kind::Scalar;  // "key=" sets an empty string rather than deleting the key
  } else {
    YAML::Node yaml;
    try {
      yaml = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(origin + ": malformed YAML value: " + e.msg);
    }
    value = from_yaml(yaml, "", 0);
  }
  set_origin(value, origin);
  if (key == "base") throw ConfigError(origin + ": 'base' can only be set inside a config file");
  ConfigNode& target = ensure_path(*root_, key, origin);
  merge_into(target, std::move(value));
}

template <typename T>
T Config::get(const std::string& key) {
  return read_value<T>(*root_, key, nullptr, nullptr);
}

template <typename T>
T Config::get(const std::string& key, const T& fallback) {
  return read_value<T>(*root_, key, &fallback, nullptr);
}

template <typename T>
T Config::get(const std::string& key, const T& fallback, const T& min, const T& max) {
  return read_value<T>(*root_, key, &fallback, [&](const T& value) -> std::string {
    if (value >= min && value <= max) return "";
    return Value<T>::show(value) + " is out of range [" + Value<T>::show(min) + ", " + Value<T>::show(max) + "]";
  });
}

template <typename T>
T Config::get(const std::string& key, const T& fallback, const std::vector<T>& choices) {
  return read_value<T>(*root_, key, &fallback, [&](const T& value) -> std::string {
    if (std::find(choices.begin(), choices.end(), value) != choices.end()) return "";
    std::string list;
    for (const T& choice : choices) list += (list.empty() ? "" : ", ") + Value<T>::show(choice);
    return "\"" + Value<T>::show(value) + "\" is not one of: " + list;
  });
}

bool Config::has(const std::string& key) const {
  const ConfigNode* node = find_path(*root_, key);
  return node && node->kind != Kind::Null;
}

std::vector<std::string> Config::subkeys(const std::string& key) {
  ConfigNode* node = find_path(*root_, key);
  if (!node || node->kind == Kind::Null) return {};
  if (node->kind != Kind::Map) fail_at(*node, key, "expected a map, got " + describe(*node));
  node->used = true;
  return node->keys;
}

std::string Config::origin(const std::string& key) const {
  const ConfigNode* node = find_path(*root_, key);
  return node ? node->origin : "";
}

void Config::check_unused() const {
  std::vector<std::string> unused;
  for (size_t i = 0; i < root_->keys.size(); ++i) collect_unused(root_->values[i], root_->keys[i], unused);
  if (unused.empty()) return;
  std::string message = std::to_string(unused.size()) + " config key(s) were never read (unknown key or typo?):";
  for (const std::string& line : unused) message += "\n  " + line;
  throw ConfigError(message);
}

std::string Config::resolved_yaml() const {
  YAML::Emitter out;
  emit(out, *root_);
  return std::string(out.c_str()) + "\n";
}

#define AFFCTX_CONFIG_GETTERS(T)                                              \
  template T Config::get<T>(const std::string&);                              \
  template T Config::get<T>(const std::string&, const T&);
AFFCTX_CONFIG_GETTERS(bool)
AFFCTX_CONFIG_GETTERS(int)
AFFCTX_CONFIG_GETTERS(int64_t)
AFFCTX_CONFIG_GETTERS(double)
AFFCTX_CONFIG_GETTERS(std::string)
AFFCTX_CONFIG_GETTERS(std::vector<int>)
AFFCTX_CONFIG_GETTERS(std::vector<double>)
AFFCTX_CONFIG_GETTERS(std::vector<std::string>)
#undef AFFCTX_CONFIG_GETTERS

template int Config::get<int>(const std::string&, const int&, const int&, const int&);
template int64_t Config::get<int64_t>(const std::string&, const int64_t&, const int64_t&, const int64_t&);
template double Config::get<double>(const std::string&, const double&, const double&, const double&);
template int Config::get<int>(const std::string&, const int&, const std::vector<int>&);
template int64_t Config::get<int64_t>(const std::string&, const int64_t&, const std::vector<int64_t>&);
template double Config::get<double>(const std::string&, const double&, const std::vector<double>&);
template std::string Config::get<std::string>(const std::string&, const std::string&,
                                              const std::vector<std::string>&);

}  // namespace affctx
