// Deck keys declared once (private to src/io). A Key<S> is one key of a table that fills the
// struct S: its name, what it accepts, its default, its help text, whether it is physics, and
// the member of S it fills. From the same declaration come the reader (read_keys), the
// resolved-deck writer (write_keys), the --set checks and the fingerprint's key list
// (deck_schema.hpp) and the tables of docs/deck-reference.md (`segdem keys --markdown`).
// The lists themselves are in deck_keys.cpp.
#pragma once

#include "deck_table.hpp"

#include <functional>

namespace segdem::deck {

// How a key is filled when the deck leaves it out: required, a fixed value, or derived by the
// section's reader from other keys (it fills the member before read_keys).
struct Required {};
inline constexpr Required kRequired{};
struct Derived {
  std::string_view how; // for the reference: "0.25 × smallest diameter"
};
template <class T>
struct Default {
  Default(Required) {}
  Default(Derived d) : derived(d.how) {}
  Default(T v, std::string_view note = {}) : value(std::move(v)), note(note) {}
  std::optional<T> value;
  std::string_view derived;
  std::string_view note; // for the reference, after the value: "none", "no limit"
};

// The TOML text of a value, as the resolved deck writes it (it reads back as the same value).
std::string toml_number(double x);
std::string toml_vector(const Vec3& v);
std::string toml_bool(bool b);
std::string toml_string(std::string_view s);

template <class S>
struct Key {
  KeyInfo info;
  std::function<void(const Table&, S&)> read;
  std::function<std::string(const S&)> write;
  std::function<std::string(const S&)> comment; // after the value in the resolved deck
  std::function<bool(const S&)> written;        // false: left out of the resolved deck

  // A check of the value just read (non-empty, one of a set) with its own message.
  Key then(std::function<void(const Table&, const S&)> check) && {
    auto read_value = std::move(read);
    read = [read_value, check](const Table& t, S& s) {
      read_value(t, s);
      check(t, s);
    };
    return std::move(*this);
  }
  Key only(std::string_view variants) && {
    info.only = variants;
    return std::move(*this);
  }
  Key not_physics() && {
    info.physics = false;
    return std::move(*this);
  }
  Key typed(std::string type) && { // the reference's type column, where the bounds do not say it
    info.type = std::move(type);
    return std::move(*this);
  }
  Key noted(std::function<std::string(const S&)> c) && {
    comment = std::move(c);
    return std::move(*this);
  }
  Key written_if(std::function<bool(const S&)> w) && {
    written = std::move(w);
    return std::move(*this);
  }
};

inline KeyInfo key_info(std::string_view name, std::string type, std::string fallback,
                        std::string_view doc) {
  KeyInfo k;
  k.name = name;
  k.type = std::move(type);
  k.fallback = std::move(fallback);
  k.doc = std::string(doc);
  return k;
}

// The reference's columns for a value and its default.
std::string real_type(const Bounds& b, std::string_view name);
std::string integer_type(const IntBounds& b, std::string_view name);
std::string choice_type(const std::vector<std::string_view>& names);
template <class T>
std::string default_column(const Default<T>& d, const std::string& value_text) {
  if (d.value)
    return "`" + value_text + "`" + (d.note.empty() ? "" : " (" + std::string(d.note) + ")");
  if (!d.derived.empty()) return std::string(d.derived);
  return "*required*";
}

namespace detail {

// Reads `key` into `member`: `get(fallback)` is the typed getter of Table.
template <class T, class Get>
void fill(const Table& t, std::string_view key, const Default<T>& d, T& member, Get get) {
  if (d.value)
    member = get(d.value);
  else if (d.derived.empty() || t.has(key))
    member = get(std::optional<T>{});
}

} // namespace detail

template <class S>
Key<S> real(std::string_view name, double S::*m, Bounds b, std::type_identity_t<Default<double>> d,
            std::string_view doc) {
  Key<S> k;
  k.info = key_info(name, real_type(b, name),
                    default_column(d, d.value ? toml_number(*d.value) : ""), doc);
  k.info.derived = !d.derived.empty();
  k.read = [=](const Table& t, S& s) {
    detail::fill(t, name, d, s.*m, [&](std::optional<double> f) { return t.real(name, b, f); });
  };
  k.write = [m](const S& s) { return toml_number(s.*m); };
  return k;
}

template <class S, class M>
Key<S> integer(std::string_view name, M S::*m, IntBounds b,
               std::type_identity_t<Default<std::int64_t>> d, std::string_view doc) {
  Key<S> k;
  k.info = key_info(name, integer_type(b, name),
                    default_column(d, d.value ? std::to_string(*d.value) : ""), doc);
  k.info.derived = !d.derived.empty();
  k.read = [=](const Table& t, S& s) {
    std::int64_t v = static_cast<std::int64_t>(s.*m);
    detail::fill(t, name, d, v,
                 [&](std::optional<std::int64_t> f) { return t.integer(name, b, f); });
    s.*m = static_cast<M>(v);
  };
  k.write = [m](const S& s) { return std::to_string(s.*m); };
  return k;
}

template <class S>
Key<S> boolean(std::string_view name, bool S::*m, std::type_identity_t<Default<bool>> d,
               std::string_view doc) {
  Key<S> k;
  k.info = key_info(name, "bool", default_column(d, d.value ? toml_bool(*d.value) : ""), doc);
  k.info.derived = !d.derived.empty();
  k.read = [=](const Table& t, S& s) {
    detail::fill(t, name, d, s.*m, [&](std::optional<bool> f) { return t.boolean(name, f); });
  };
  k.write = [m](const S& s) { return toml_bool(s.*m); };
  return k;
}

// `meaning` completes messages: "expected a string (<meaning>)".
template <class S>
Key<S> text(std::string_view name, std::string S::*m, std::string_view meaning,
            std::type_identity_t<Default<std::string>> d, std::string_view doc) {
  Key<S> k;
  k.info = key_info(name, "string", default_column(d, d.value ? toml_string(*d.value) : ""), doc);
  k.info.derived = !d.derived.empty();
  k.read = [=](const Table& t, S& s) {
    detail::fill(t, name, d, s.*m,
                 [&](std::optional<std::string> f) { return t.text(name, meaning, f); });
  };
  k.write = [m](const S& s) { return toml_string(s.*m); };
  return k;
}

// `direction`: a non-zero vector, stored as a unit vector (deck_keys.cpp: unit_vector).
Vec3 unit_vector(const Table& t, std::string_view key, Vec3 v);

template <class S>
Key<S> vector(std::string_view name, Vec3 S::*m, std::string_view meaning,
              std::type_identity_t<Default<Vec3>> d, std::string_view doc, bool direction = false) {
  Key<S> k;
  k.info = key_info(name, direction ? "vector ≠ 0" : "vector",
                    default_column(d, d.value ? toml_vector(*d.value) : ""), doc);
  k.info.derived = !d.derived.empty();
  k.read = [=](const Table& t, S& s) {
    detail::fill(t, name, d, s.*m, [&](std::optional<Vec3> f) { return t.vec3(name, meaning, f); });
    if (direction) s.*m = unit_vector(t, name, s.*m);
  };
  k.write = [m](const S& s) { return toml_vector(s.*m); };
  return k;
}

template <class S, class E, std::size_t N>
Key<S> choice(std::string_view name, E S::*m, const std::array<Choice<E>, N>& choices,
              std::type_identity_t<Default<E>> d, std::string_view doc) {
  std::vector<std::string_view> names;
  for (const Choice<E>& c : choices) names.push_back(c.name);
  Key<S> k;
  k.info = key_info(name, choice_type(names),
                    default_column(d, d.value ? toml_string(name_of(choices, *d.value)) : ""), doc);
  k.info.derived = !d.derived.empty();
  k.read = [=, &choices](const Table& t, S& s) {
    detail::fill(t, name, d, s.*m, [&](std::optional<E> f) { return t.choice(name, choices, f); });
  };
  k.write = [m, &choices](const S& s) { return toml_string(name_of(choices, s.*m)); };
  return k;
}

// A key whose reading needs more than one value (it is described here and read by hand).
template <class S>
Key<S> custom(KeyInfo info, std::function<void(const Table&, S&)> read,
              std::function<std::string(const S&)> write) {
  Key<S> k;
  k.info = std::move(info);
  k.read = std::move(read);
  k.write = std::move(write);
  return k;
}

// Reads the keys of `keys` that a table of `variant` has ("" every key), in their order.
template <class S>
void read_keys(const Table& t, const std::vector<Key<S>>& keys, S& s,
               std::string_view variant = {}) {
  for (const Key<S>& k : keys)
    if (k.info.has(variant)) k.read(t, s);
}

// The resolved deck's lines of `s`.
class Writer {
public:
  void section(std::string_view header);
  void key(std::string_view k, const std::string& value, std::string_view comment = {});
  std::string str() const { return out_; }

private:
  std::string out_;
};

template <class S>
void write_keys(Writer& w, const std::vector<Key<S>>& keys, const S& s,
                std::string_view variant = {}) {
  for (const Key<S>& k : keys) {
    if (!k.info.has(variant) || (k.written && !k.written(s))) continue;
    w.key(k.info.name, k.write(s), k.comment ? k.comment(s) : std::string());
  }
}

// The declared keys of each table (deck_keys.cpp), in the order they are read and written.
const std::vector<Key<Scene>>& run_keys();     // [run]
const std::vector<Key<Scene>>& domain_keys();  // [domain]
const std::vector<Key<Scene>>& gravity_keys(); // [gravity]
const std::vector<Key<SpeciesSpec>>& species_table_keys();
const std::vector<Key<ContactSpec>>& contact_table_keys();
const std::vector<Key<ContactSpec>>& rolling_table_keys();
const std::vector<Key<WallSpec>>& wall_table_keys(); // name and type, every wall
const std::vector<Key<PlaneWall>>& plane_table_keys();
const std::vector<Key<ConeWall>>& cone_table_keys();
const std::vector<Key<CylinderWall>>& cylinder_table_keys();
// The keys of a wall shape (a shape without its keys does not compile).
inline const std::vector<Key<PlaneWall>>& shape_keys(const PlaneWall&) {
  return plane_table_keys();
}
inline const std::vector<Key<ConeWall>>& shape_keys(const ConeWall&) {
  return cone_table_keys();
}
inline const std::vector<Key<CylinderWall>>& shape_keys(const CylinderWall&) {
  return cylinder_table_keys();
}
const std::vector<Key<FeedSpec>>& feed_table_keys(); // by shape: only("circle") / only("slot")
const std::vector<Key<PackSpec>>& pack_table_keys();
const std::vector<Key<InitSpec>>& init_table_keys();
const std::vector<Key<ParticleSpec>>& particle_table_keys(); // species is read by hand
const std::vector<Key<TimeSpec>>& time_table_keys();
const std::vector<Key<NeighborSpec>>& neighbor_table_keys();
const std::vector<Key<OutputSpec>>& output_table_keys();
const std::vector<Key<CheckpointSpec>>& checkpoint_table_keys();
const std::vector<Key<BalanceSpec>>& balance_table_keys();

} // namespace segdem::deck
