// Reading typed, range-checked values out of a parsed TOML table, with messages that name
// "file:line:column", the full dotted key, the value as written and what was expected.
// Private to src/io: the deck reader, the --set overrides and the resolved-deck writer use it.
#pragma once

#include "deck_schema.hpp"
#include "segdem/io/deck.hpp"

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <toml++/toml.h>
#include <type_traits>
#include <vector>

namespace segdem::deck {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// One --set override as given on the command line.
struct Override {
  std::string text;  // "--set contact.mu_pp=0.4", used as the location in messages
  std::string key;   // "contact.mu_pp"
  std::string value; // "0.4", as typed
};

[[noreturn]] void fail(const std::string& message);

// The shortest decimal text that reads back as the same double ("1e-05", "0.3", "inf").
std::string shortest(double x);
std::string vec_text(const Vec3& v);
// A derived number for messages and reports, to 4 significant digits ("5.19e-05").
std::string approx(double x);

// The candidate closest to `word` by edit distance, if it is close enough to be a likely typo.
std::optional<std::string_view> closest(std::string_view word, Keys candidates);
// " (did you mean 'x'?)" with the closest candidate (after `prefix`), or "" if none is close.
std::string did_you_mean(std::string_view word, Keys candidates, std::string_view prefix = {},
                         char quote = '\'');

// Where the deck came from: the file name used in messages, its lines (to quote values as they
// were written) and the overrides applied to it.
class Context {
public:
  Context(std::string file, std::string_view text);

  const std::string& file() const { return file_; }
  const std::vector<Override>& overrides() const { return overrides_; }
  void add_override(Override o);

  // "file:line:column" of a source region; the override text for a value set by --set.
  // `key` (dotted) finds the override for nodes created by one, which have no source.
  std::string where(const toml::source_region& region, std::string_view key) const;
  // The value as written in the deck or the override, or as TOML when it spans lines.
  std::string value_text(const toml::node& node) const;

private:
  const std::vector<std::string>* lines_of(const toml::source_region& region) const;

  std::string file_;
  std::vector<std::string> lines_;
  std::vector<Override> overrides_;
  std::vector<std::vector<std::string>> override_lines_; // "x = <value>", one per override
};

// The accepted range of a real value. `meaning` completes "expected <range> (<meaning>)".
struct Bounds {
  double lo = -kInf;
  bool lo_open = false;
  double hi = kInf;
  bool hi_open = false;
  std::string_view meaning;
  bool allow_infinite = false;
};
inline Bounds positive(std::string_view meaning) {
  return {0, true, kInf, false, meaning};
}
inline Bounds non_negative(std::string_view meaning) {
  return {0, false, kInf, false, meaning};
}
inline Bounds closed(double lo, double hi, std::string_view meaning) {
  return {lo, false, hi, false, meaning};
}
inline Bounds any_finite(std::string_view meaning) {
  return {-kInf, false, kInf, false, meaning};
}

struct IntBounds {
  std::int64_t lo = std::numeric_limits<std::int64_t>::min();
  std::int64_t hi = std::numeric_limits<std::int64_t>::max();
  std::string_view meaning;
};

// A view of one deck table with its dotted path ("species[1]", "contact.rolling").
class Table {
public:
  Table(const Context& ctx, const toml::table& table, std::string path);

  // Rejects any key not in `keys`, suggesting the closest; `owner` ("a cone wall") is named
  // in the message when the key set depends on the table's type. Getters then accept only
  // these keys (a guard against the reader and the schema drifting apart).
  void expect_keys(Keys keys, std::string_view owner = {});

  const Context& context() const { return *ctx_; }
  const std::string& path() const { return path_; }
  std::string key_path(std::string_view key) const;
  const toml::node* find(std::string_view key) const;
  bool has(std::string_view key) const { return find(key) != nullptr; }
  // The location of the table, or of the key's value (the table's when the key is absent).
  std::string where() const;
  std::string where(std::string_view key) const;
  // "<where>: <key> = <value as written>"
  std::string quoted(std::string_view key) const;

  double real(std::string_view key, const Bounds& b, std::optional<double> fallback = {}) const;
  std::int64_t integer(std::string_view key, const IntBounds& b,
                       std::optional<std::int64_t> fallback = {}) const;
  bool boolean(std::string_view key, std::optional<bool> fallback = {}) const;
  std::string text(std::string_view key, std::string_view meaning,
                   std::optional<std::string> fallback = {}) const;
  Vec3 vec3(std::string_view key, std::string_view meaning,
            std::optional<Vec3> fallback = {}) const;
  template <class E, std::size_t N>
  E choice(std::string_view key, const std::array<Choice<E>, N>& choices,
           std::type_identity_t<std::optional<E>> fallback = {}) const;

  // The sub-table `key`, if present (an error if it is not a table).
  std::optional<Table> subtable(std::string_view key) const;
  // The elements of the array of tables `key`, named key[0], key[1], ...
  std::vector<Table> tables(std::string_view key) const;

  [[noreturn]] void fail_value(std::string_view key, std::string_view expected) const;
  [[noreturn]] void fail_missing(std::string_view key, std::string_view meaning) const;

private:
  const toml::node& require(std::string_view key, std::string_view meaning) const;
  [[noreturn]] void fail_type(std::string_view key, std::string_view expected) const;
  void check_declared(std::string_view key) const;

  const Context* ctx_;
  const toml::table* table_;
  std::string path_;
  Keys keys_;
};

// The sub-table `name` of `parent` with its keys checked; an empty table when the deck does not
// have it, so that every key takes its default.
Table section(const Table& parent, std::string_view name, Keys keys);
// Fails with "file: missing required section <what>" unless the root has `name`.
void require_section(const Table& root, std::string_view name, std::string_view what);

// "a, b, c"
std::string join(Keys keys);
// "\"a\", \"b\" or \"c\""
std::string quoted_names(const std::vector<std::string_view>& names);
// "a string", "an integer", ... for type errors.
std::string_view type_name(const toml::node& node);
// "diameter > 0", "0 <= poisson_ratio < 0.5"
std::string describe(const Bounds& b, std::string_view name);

template <class E, std::size_t N>
E Table::choice(std::string_view key, const std::array<Choice<E>, N>& choices,
                std::type_identity_t<std::optional<E>> fallback) const {
  std::vector<std::string_view> names;
  for (const Choice<E>& c : choices) names.push_back(c.name);
  const std::string expected = "expected one of " + quoted_names(names);
  const toml::node* node = find(key);
  if (!node) {
    check_declared(key);
    if (fallback) return *fallback;
    fail_missing(key, "one of " + quoted_names(names));
  }
  const auto* s = node->as_string();
  if (!s) fail_type(key, expected);
  if (const std::optional<E> v = value_of(choices, s->get())) return *v;
  fail_value(key, expected + did_you_mean(s->get(), names, {}, '"'));
}

} // namespace segdem::deck
