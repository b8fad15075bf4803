// The typed TOML table reader (toml_reader.h).
#include "toml_reader.h"

#include <cassert>
#include <charconv>
#include <cmath>
#include <sstream>

namespace kinhaptics::scenes::internal {
namespace {

// "case[3].obstacles[0]" -> "case.obstacles": indexed tables share their section's key list.
std::string Section(const std::string& prefix) {
  std::string s;
  int depth = 0;
  for (char ch : prefix) {
    if (ch == '[') ++depth;
    if (depth == 0) s += ch;
    if (ch == ']') --depth;
  }
  return s;
}

}  // namespace

std::string NodeText(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else if (n.is_table()) {
    os << "a table";
  } else if (auto a = n.as_array()) {
    os << *a;
  } else if (auto f = n.as_floating_point()) {
    // The shortest text that reads back as v: 10.0000001 stays "10.0000001" (a stream's 6 digits say "10").
    const double v = f->get();
    char buf[32];
    os << std::string_view(buf, static_cast<std::size_t>(std::to_chars(buf, buf + sizeof(buf), v).ptr - buf));
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) os << ".0";
  } else if (auto i = n.as_integer()) {
    os << i->get();
  } else if (auto b = n.as_boolean()) {
    os << (b->get() ? "true" : "false");
  } else {
    os << "a " << n.type();
  }
  return os.str();
}

std::string TableReader::Field(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

void TableReader::Fail(const toml::node& at, const std::string& field, const std::string& message,
                       const std::string& got) const {
  ParseError e;
  e.file = file_;
  e.line = static_cast<int>(at.source().begin.line);
  e.column = static_cast<int>(at.source().begin.column);
  e.field = field;
  e.message = message;
  e.got = got;
  throw ReadFailure{e};
}

void TableReader::FailKey(std::string_view key, const std::string& message) const {
  const toml::node* n = table_.get(key);
  Fail(n != nullptr ? *n : table_, Field(key), message, n != nullptr ? NodeText(*n) : std::string());
}

void TableReader::FailTable(const std::string& message, const std::string& got) const {
  Fail(table_, prefix_.empty() ? "(top level)" : prefix_, message, got);
}

const toml::node* TableReader::Get(std::string_view key) {
  // Every key the reader asks for is listed by keys_ (the README test checks each is documented).
  assert(IsKnown(key));
  used_.insert(std::string(key));
  return table_.get(key);
}

double TableReader::Number(std::string_view key, double def, std::string_view unit) {
  const toml::node* n = Get(key);
  if (n == nullptr) return def;
  return AsNumber(*n, Field(key), unit);
}

double TableReader::AsNumber(const toml::node& n, const std::string& field, std::string_view unit) const {
  double v = 0;
  if (auto f = n.as_floating_point()) {
    v = f->get();
  } else if (auto i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    Fail(n, field, "expected a number " + std::string(unit), NodeText(n));
  }
  if (!std::isfinite(v)) Fail(n, field, "expected a finite number " + std::string(unit), NodeText(n));
  return v;
}

double TableReader::Positive(std::string_view key, double def, std::string_view unit) {
  const double v = Number(key, def, unit);
  if (!(v > 0.0)) FailKey(key, "must be > 0 " + std::string(unit));
  return v;
}

double TableReader::InRange(std::string_view key, double def, double lo, double hi, std::string_view unit) {
  const double v = Number(key, def, unit);
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << "must be in [" << lo << ", " << hi << "] " << unit;
    FailKey(key, os.str());
  }
  return v;
}

double TableReader::PositiveAtMost(std::string_view key, double def, double max, std::string_view unit) {
  const double v = Positive(key, def, unit);
  if (!(v <= max)) {
    std::ostringstream os;
    os << "must be > 0 and at most " << max << " " << unit;
    FailKey(key, os.str());
  }
  return v;
}

double TableReader::NonNegative(std::string_view key, double def, std::string_view unit) {
  const double v = Number(key, def, unit);
  if (!(v >= 0.0)) FailKey(key, "must be >= 0 " + std::string(unit));
  return v;
}

std::string TableReader::String(std::string_view key, const std::string& def) {
  const toml::node* n = Get(key);
  if (n == nullptr) return def;
  auto s = n->as_string();
  if (s == nullptr) Fail(*n, Field(key), "expected a string", NodeText(*n));
  return s->get();
}

bool TableReader::Bool(std::string_view key, bool def) {
  const toml::node* n = Get(key);
  if (n == nullptr) return def;
  auto b = n->as_boolean();
  if (b == nullptr) Fail(*n, Field(key), "expected true or false", NodeText(*n));
  return b->get();
}

int TableReader::Sign(std::string_view key, int def) {
  const toml::node* n = Get(key);
  if (n == nullptr) return def;
  return AsSign(*n, Field(key));
}

int TableReader::AsSign(const toml::node& n, const std::string& field) const {
  auto i = n.as_integer();
  if (i == nullptr || (i->get() != 1 && i->get() != -1)) Fail(n, field, "expected the integer +1 or -1", NodeText(n));
  return static_cast<int>(i->get());
}

const toml::array* TableReader::Array(std::string_view key) {
  const toml::node* n = Get(key);
  if (n == nullptr) return nullptr;
  auto a = n->as_array();
  if (a == nullptr) Fail(*n, Field(key), "expected an array", NodeText(*n));
  return a;
}

std::optional<Eigen::Vector2d> TableReader::Point(std::string_view key) {
  auto v = Numbers<2>(key, "[m] as [x, y]");
  if (!v) return std::nullopt;
  return Eigen::Vector2d((*v)[0], (*v)[1]);
}

const toml::table* TableReader::SubTable(std::string_view key) {
  const toml::node* n = Get(key);
  if (n == nullptr) return nullptr;
  auto t = n->as_table();
  if (t == nullptr) Fail(*n, Field(key), "expected a table", NodeText(*n));
  return t;
}

void TableReader::CheckUnknown() const {
  const toml::node* first = nullptr;
  std::string first_key;
  for (const auto& [k, v] : table_) {
    if (used_.count(std::string(k.str())) != 0) continue;
    const auto& src = k.source().begin;
    if (first == nullptr || src.line < first->source().begin.line ||
        (src.line == first->source().begin.line && src.column < first->source().begin.column)) {
      first = &v;
      first_key = std::string(k.str());
    }
  }
  if (first != nullptr) {
    const auto it = table_.find(first_key);
    ParseError e;
    e.file = file_;
    e.line = static_cast<int>(it->first.source().begin.line);
    e.column = static_cast<int>(it->first.source().begin.column);
    if (e.line == 0) {
      e.line = static_cast<int>(first->source().begin.line);
      e.column = static_cast<int>(first->source().begin.column);
    }
    e.field = Field(first_key);
    e.message = "unknown key" + KnownKeysHint();
    e.got = first_key;
    throw ReadFailure{e};
  }
}

bool TableReader::IsKnown(std::string_view key) const {
  for (const auto& k : keys_(Section(prefix_))) {
    if (k == key) return true;
  }
  return false;
}

std::string TableReader::KnownKeysHint() const {
  const auto keys = keys_(Section(prefix_));
  if (keys.empty()) return {};
  std::string s = "; known keys here:";
  for (const auto& k : keys) s += " " + k;
  return s;
}

}  // namespace kinhaptics::scenes::internal
