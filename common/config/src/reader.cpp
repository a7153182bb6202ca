// Strict YAML reader over yaml-cpp: consumption tracking, typed getters, located errors.
#include "vigil/config/reader.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "vigil/config/yaml_limits.hpp"
#include "vigil/core/parse_number.hpp"

namespace vigil::config {

const char* to_string(ConfigError e) noexcept {
  switch (e) {
    case ConfigError::FileNotFound:
      return "file not found";
    case ConfigError::Syntax:
      return "syntax error";
    case ConfigError::UnknownKey:
      return "unknown key";
    case ConfigError::DuplicateKey:
      return "duplicate key";
    case ConfigError::MissingKey:
      return "missing key";
    case ConfigError::WrongType:
      return "wrong type";
    case ConfigError::OutOfRange:
      return "out of range";
    case ConfigError::InvalidValue:
      return "invalid value";
  }
  return "unknown config error";
}

namespace detail {

struct Item {
  std::string key;
  YAML::Mark mark;
  YAML::Node value;
  bool consumed = false;
};

struct Entry {
  std::string path;
  YAML::Mark mark;
  std::vector<Item> items;
};

struct State {
  std::string origin;
  YAML::Node root;
  std::vector<Entry> entries;
  std::optional<ConfigErrorInfo> error;
};

}  // namespace detail

namespace {

std::string loc(const std::string& origin, const YAML::Mark& m) {
  if (m.line < 0) return origin;
  return origin + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string join(const std::string& prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  if (key.empty()) return prefix;
  return prefix + "." + std::string(key);
}

std::string fmt_num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string range_text(const Range& r) {
  std::string u = r.unit.empty() ? "" : " " + std::string(r.unit);
  return "[" + fmt_num(r.min) + ", " + fmt_num(r.max) + "]" + u;
}

const char* kind_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined node";
  }
}

/// Registers a mapping as an entry; records duplicate keys as an error.
int add_entry(detail::State& s, const YAML::Node& map, const std::string& path) {
  detail::Entry e;
  e.path = path;
  e.mark = map.Mark();
  for (auto it = map.begin(); it != map.end(); ++it) {
    detail::Item item;
    if (!it->first.IsScalar()) {
      if (!s.error) {
        s.error = ConfigErrorInfo{ConfigError::WrongType,
                                  loc(s.origin, it->first.Mark()) + ": " +
                                      (path.empty() ? std::string("top level") : path) +
                                      ": keys must be plain scalars"};
      }
      continue;
    }
    item.key = it->first.Scalar();
    item.mark = it->first.Mark();
    item.value = it->second;
    for (const auto& other : e.items) {
      if (other.key == item.key && !s.error) {
        s.error = ConfigErrorInfo{ConfigError::DuplicateKey,
                                  loc(s.origin, item.mark) + ": " + join(path, item.key) +
                                      ": duplicate key (first at line " +
                                      std::to_string(other.mark.line + 1) + ")"};
      }
    }
    e.items.push_back(std::move(item));
  }
  s.entries.push_back(std::move(e));
  return static_cast<int>(s.entries.size()) - 1;
}

}  // namespace

Reader::Reader(std::shared_ptr<detail::State> state, int entry)
    : state_(std::move(state)), entry_(entry) {
  if (entry_ >= 0) path_ = state_->entries[static_cast<std::size_t>(entry_)].path;
}
Reader::~Reader() = default;

ConfigResult<Reader> Reader::from_file(const std::filesystem::path& file) {
  auto text = read_config_file(file);
  if (!text) return text.error();
  auto r = from_string(*text, file.string());
  // An empty file (or one of comments only) would silently mean "every default": a
  // parameter file that was truncated or is the wrong file must not drop safety settings.
  if (r && r->keys().empty()) {
    return ConfigErrorInfo{ConfigError::MissingKey,
                           file.string() +
                               ": the parameter file is empty (no sections); a params file must "
                               "set what it is for (docs/params.md)"};
  }
  return r;
}

ConfigResult<Reader> Reader::from_string(const std::string& text, const std::string& origin) {
  if (auto st = check_yaml_limits(text, origin); !st) return st.error();
  auto s = std::make_shared<detail::State>();
  s->origin = origin;
  try {
    s->root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ConfigErrorInfo{ConfigError::Syntax, loc(origin, e.mark) + ": " + e.msg};
  }
  if (s->root.IsNull()) {
    s->root = YAML::Node(YAML::NodeType::Map);  // an empty file: all defaults
  }
  if (!s->root.IsMap()) {
    return ConfigErrorInfo{
        ConfigError::WrongType,
        loc(origin, s->root.Mark()) + ": top level must be a mapping, found " + kind_name(s->root)};
  }
  const int e = add_entry(*s, s->root, "");
  return Reader(std::move(s), e);
}

bool Reader::present() const noexcept { return entry_ >= 0; }
const std::string& Reader::origin() const noexcept { return state_->origin; }
bool Reader::failed() const noexcept { return state_->error.has_value(); }

std::string Reader::path(std::string_view key) const { return join(path_, key); }

std::vector<std::string> Reader::keys() const {
  std::vector<std::string> out;
  if (entry_ < 0) return out;
  for (const auto& it : state_->entries[static_cast<std::size_t>(entry_)].items)
    out.push_back(it.key);
  return out;
}

namespace {
detail::Item* find(detail::State& s, int entry, std::string_view key) {
  if (entry < 0) return nullptr;
  for (auto& it : s.entries[static_cast<std::size_t>(entry)].items) {
    if (it.key == key) return &it;
  }
  return nullptr;
}
}  // namespace

bool Reader::has(std::string_view key) const { return find(*state_, entry_, key) != nullptr; }

std::string Reader::where(std::string_view key) const {
  if (entry_ < 0) return state_->origin;
  if (!key.empty()) {
    if (auto* it = find(*state_, entry_, key)) return loc(state_->origin, it->mark);
  }
  return loc(state_->origin, state_->entries[static_cast<std::size_t>(entry_)].mark);
}

void Reader::fail(std::string_view key, ConfigError code, const std::string& reason) {
  if (state_->error) return;
  state_->error = ConfigErrorInfo{code, where(key) + ": " + path(key) + ": " + reason};
}

void Reader::skip(std::string_view key) {
  if (auto* it = find(*state_, entry_, key)) it->consumed = true;
}

void Reader::skip_known_sections() {
  if (entry_ < 0) return;
  for (auto& it : state_->entries[static_cast<std::size_t>(entry_)].items) {
    for (auto known : kKnownSections) {
      if (it.key == known) it.consumed = true;
    }
  }
}

Status<ConfigErrorInfo> Reader::finish() const {
  if (state_->error) return *state_->error;
  for (const auto& e : state_->entries) {
    for (const auto& it : e.items) {
      if (it.consumed) continue;
      std::string reason;
      if (e.path.empty()) {
        reason = "unknown top-level section (known:";
        for (auto k : kKnownSections) reason += " " + std::string(k);
        reason += ")";
      } else {
        reason = "unknown key";  // the line and column lead the message
      }
      return ConfigErrorInfo{ConfigError::UnknownKey, loc(state_->origin, it.mark) + ": " +
                                                          join(e.path, it.key) + ": " + reason};
    }
  }
  return {};
}

namespace {
/// Looks a key up and consumes it; reports a missing required key.
detail::Item* take(Reader& r, detail::State& s, int entry, std::string_view key, bool required) {
  auto* it = find(s, entry, key);
  if (it) {
    it->consumed = true;
    return it;
  }
  if (required) r.fail(key, ConfigError::MissingKey, "required key is missing");
  return nullptr;
}
}  // namespace

Reader Reader::section(std::string_view key, bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) {
    Reader r(state_, -1);
    r.path_ = path(key);
    return r;
  }
  if (it->value.IsNull()) {  // "key:" with nothing: an empty section
    Reader r(state_, -1);
    r.path_ = path(key);
    return r;
  }
  if (!it->value.IsMap()) {
    fail(key, ConfigError::WrongType,
         std::string("expected a mapping, found ") + kind_name(it->value));
    Reader r(state_, -1);
    r.path_ = path(key);
    return r;
  }
  const int e = add_entry(*state_, it->value, path(key));
  return Reader(state_, e);
}

std::vector<Reader> Reader::list(std::string_view key, std::size_t min_count, std::size_t max_count,
                                 bool required) {
  std::vector<Reader> out;
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it || it->value.IsNull()) {
    if (it && min_count > 0) {
      fail(key, ConfigError::OutOfRange,
           "expected at least " + std::to_string(min_count) + " entries");
    }
    return out;
  }
  if (!it->value.IsSequence()) {
    fail(key, ConfigError::WrongType,
         std::string("expected a list, found ") + kind_name(it->value));
    return out;
  }
  const std::size_t n = it->value.size();
  if (n < min_count || n > max_count) {
    fail(key, ConfigError::OutOfRange,
         std::to_string(n) + " entries, expected " + std::to_string(min_count) + " to " +
             std::to_string(max_count));
    return out;
  }
  const YAML::Node seq = it->value;
  for (std::size_t i = 0; i < n; ++i) {
    const YAML::Node el = seq[i];
    const std::string p = path(key) + "[" + std::to_string(i) + "]";
    if (!el.IsMap()) {
      if (!state_->error) {
        state_->error = ConfigErrorInfo{ConfigError::WrongType,
                                        loc(state_->origin, el.Mark()) + ": " + p +
                                            ": expected a mapping, found " + kind_name(el)};
      }
      return {};
    }
    out.push_back(Reader(state_, add_entry(*state_, el, p)));
  }
  return out;
}

namespace {
/// The strict number parser on the scalar's text (no ".inf", hex, or trailing junk).
bool decode_double(const YAML::Node& n, double& v) {
  if (!n.IsScalar()) return false;
  const auto r = parse_double(n.Scalar());
  if (!r) return false;
  v = *r;
  return true;
}

bool decode_int(const YAML::Node& n, std::int64_t& v) {
  if (!n.IsScalar()) return false;
  const auto r = parse_int<std::int64_t>(n.Scalar());
  if (!r) return false;
  v = *r;
  return true;
}
}  // namespace

double Reader::number(std::string_view key, double fallback, const Range& range, bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) return fallback;
  double v = 0.0;
  if (!decode_double(it->value, v)) {
    fail(key, ConfigError::WrongType,
         it->value.IsScalar() ? "expected a finite number, found '" + it->value.Scalar() + "'"
                              : std::string("expected a number, found ") + kind_name(it->value));
    return fallback;
  }
  if (v < range.min || v > range.max) {
    fail(key, ConfigError::OutOfRange, fmt_num(v) + " is outside " + range_text(range));
    return fallback;
  }
  return v;
}

std::int64_t Reader::integer(std::string_view key, std::int64_t fallback, const Range& range,
                             bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) return fallback;
  std::int64_t v = 0;
  if (!decode_int(it->value, v)) {
    fail(key, ConfigError::WrongType,
         it->value.IsScalar() ? "expected an integer, found '" + it->value.Scalar() + "'"
                              : std::string("expected an integer, found ") + kind_name(it->value));
    return fallback;
  }
  if (static_cast<double>(v) < range.min || static_cast<double>(v) > range.max) {
    fail(key, ConfigError::OutOfRange, std::to_string(v) + " is outside " + range_text(range));
    return fallback;
  }
  return v;
}

bool Reader::boolean(std::string_view key, bool fallback, bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) return fallback;
  bool v = false;
  if (!it->value.IsScalar() || !YAML::convert<bool>::decode(it->value, v)) {
    fail(key, ConfigError::WrongType,
         it->value.IsScalar()
             ? "expected true or false, found '" + it->value.Scalar() + "'"
             : std::string("expected true or false, found ") + kind_name(it->value));
    return fallback;
  }
  return v;
}

std::string Reader::text(std::string_view key, const std::string& fallback, bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) return fallback;
  if (!it->value.IsScalar()) {
    fail(key, ConfigError::WrongType, std::string("expected text, found ") + kind_name(it->value));
    return fallback;
  }
  return it->value.Scalar();
}

std::size_t Reader::choice(std::string_view key, std::span<const std::string_view> choices,
                           std::size_t fallback, bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) return fallback;
  if (it->value.IsScalar()) {
    for (std::size_t i = 0; i < choices.size(); ++i) {
      if (it->value.Scalar() == choices[i]) return i;
    }
  }
  std::string list;
  for (auto c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
  fail(key, ConfigError::InvalidValue,
       (it->value.IsScalar() ? "'" + it->value.Scalar() + "'" : std::string(kind_name(it->value))) +
           " is not one of: " + list);
  return fallback;
}

std::vector<double> Reader::numbers(std::string_view key, std::size_t min_count,
                                    std::size_t max_count, const Range& range,
                                    const std::vector<double>& fallback, bool required) {
  auto* it = take(*this, *state_, entry_, key, required);
  if (!it) return fallback;
  if (!it->value.IsSequence()) {
    fail(key, ConfigError::WrongType,
         std::string("expected a list of numbers, found ") + kind_name(it->value));
    return fallback;
  }
  const std::size_t n = it->value.size();
  if (n < min_count || n > max_count) {
    fail(key, ConfigError::OutOfRange,
         std::to_string(n) + " values, expected " +
             (min_count == max_count
                  ? std::to_string(min_count)
                  : std::to_string(min_count) + " to " + std::to_string(max_count)));
    return fallback;
  }
  std::vector<double> out;
  const YAML::Node seq = it->value;
  for (std::size_t i = 0; i < n; ++i) {
    double v = 0.0;
    const YAML::Node el = seq[i];
    const std::string p = path(key) + "[" + std::to_string(i) + "]";
    if (!decode_double(el, v)) {
      if (!state_->error) {
        state_->error =
            ConfigErrorInfo{ConfigError::WrongType, loc(state_->origin, el.Mark()) + ": " + p +
                                                        ": expected a finite number"};
      }
      return fallback;
    }
    if (v < range.min || v > range.max) {
      if (!state_->error) {
        state_->error = ConfigErrorInfo{
            ConfigError::OutOfRange, loc(state_->origin, el.Mark()) + ": " + p + ": " + fmt_num(v) +
                                         " is outside " + range_text(range)};
      }
      return fallback;
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace vigil::config
