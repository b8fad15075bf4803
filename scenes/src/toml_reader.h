#pragma once
// Private to scenes/: a typed reader of one TOML table (toml++) that says what is wrong as a ParseError at the
// value's FILE:LINE:COL, records the keys it was asked for, and refuses the others. It knows no schema: the
// keys a section allows come from the KeysOf function it is given (the scene's: SceneKeys).
#include <toml++/toml.h>

#include <Eigen/Core>
#include <array>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::scenes::internal {

/// Carries a ParseError out of the nested readers; caught by the one who started reading.
struct ReadFailure {
  ParseError error;
};

/// A node as the error's "(got ...)" says it: strings quoted, floats always with a decimal point
/// ("got 1.0" where an integer was expected says what is wrong, "got 1" not), arrays as written.
std::string NodeText(const toml::node& n);

/// The keys a section ("case.obstacles": indices dropped) allows, in the order the unknown-key error lists them.
using KeysOf = std::vector<std::string> (*)(std::string_view section);

class TableReader {
 public:
  TableReader(const std::string& file, const toml::table& table, std::string prefix, KeysOf keys)
      : file_(file), table_(table), prefix_(std::move(prefix)), keys_(keys) {}
  /// A reader of a table inside this one, at field (a key's Field, or an indexed "case[0]").
  TableReader In(const toml::table& table, std::string field) const {
    return TableReader(file_, table, std::move(field), keys_);
  }

  /// The dotted path of a key of this table ("case[2].target").
  std::string Field(std::string_view key) const;

  [[noreturn]] void Fail(const toml::node& at, const std::string& field, const std::string& message,
                         const std::string& got) const;
  /// At the key's value when present, else at the table.
  [[noreturn]] void FailKey(std::string_view key, const std::string& message) const;
  [[noreturn]] void FailTable(const std::string& message, const std::string& got = {}) const;

  /// The key's node (nullptr when absent), recording it as used. Every key asked for is one KeysOf lists.
  const toml::node* Get(std::string_view key);

  double Number(std::string_view key, double def, std::string_view unit);
  double AsNumber(const toml::node& n, const std::string& field, std::string_view unit) const;
  double Positive(std::string_view key, double def, std::string_view unit);
  double InRange(std::string_view key, double def, double lo, double hi, std::string_view unit);
  double PositiveAtMost(std::string_view key, double def, double max, std::string_view unit);
  double NonNegative(std::string_view key, double def, std::string_view unit);
  std::string String(std::string_view key, const std::string& def);
  bool Bool(std::string_view key, bool def);
  int Sign(std::string_view key, int def);
  int AsSign(const toml::node& n, const std::string& field) const;
  const toml::array* Array(std::string_view key);
  /// A fixed-size array of numbers.
  template <std::size_t N>
  std::optional<std::array<double, N>> Numbers(std::string_view key, std::string_view unit) {
    const toml::array* a = Array(key);
    if (a == nullptr) return std::nullopt;
    return AsNumbers<N>(*a, Field(key), unit);
  }
  template <std::size_t N>
  std::array<double, N> AsNumbers(const toml::array& a, const std::string& field, std::string_view unit) const {
    if (a.size() != N) {
      Fail(a, field, "expected " + std::to_string(N) + " numbers " + std::string(unit), NodeText(a));
    }
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = AsNumber(*a.get(i), field + "[" + std::to_string(i) + "]", unit);
    return out;
  }
  std::optional<Eigen::Vector2d> Point(std::string_view key);
  /// A sub-table; nullptr when absent.
  const toml::table* SubTable(std::string_view key);
  /// Unknown keys are errors (the first in source order is reported, with the keys known here).
  void CheckUnknown() const;

  const toml::table& table() const { return table_; }
  const std::string& file() const { return file_; }
  const std::string& prefix() const { return prefix_; }

 private:
  bool IsKnown(std::string_view key) const;
  std::string KnownKeysHint() const;

  std::string file_;
  const toml::table& table_;
  std::string prefix_;
  KeysOf keys_;
  std::set<std::string> used_;
};

}  // namespace kinhaptics::scenes::internal
