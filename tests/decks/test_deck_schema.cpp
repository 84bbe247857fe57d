// The deck schema against the reader, the resolved-deck writer, the --set checks and the
// fingerprint: every key declared once (src/io/deck_keys.cpp) must be accepted where it is
// declared, written back where it is declared, take the default the reference states, and be
// inside or outside the physics fingerprint as declared. The schema is seen only through the
// public `segdem keys` text (deck_reference), so these tests hold the declarations to what the
// user reads.
#include "segdem/io/deck.hpp"
#include "segdem/io/deck_diff.hpp"

#include <gtest/gtest.h>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace segdem {
namespace {

const std::string kDeckDir = SEGDEM_DECK_TEST_DIR;

struct SchemaKey {
  std::string name;
  std::string fallback; // the reference's default column
  bool physics = true;
};

// The keys of one reference table, parsed from the plain `segdem keys TABLE` text:
// "table.key", then "  type: ...", "  default: ...", "  <meaning>[ (not physics)]".
std::vector<SchemaKey> schema_keys(const std::string& table) {
  std::istringstream in(deck_reference(table, false));
  std::vector<SchemaKey> keys;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(table + ".", 0) == 0) {
      keys.push_back({line.substr(table.size() + 1), "", true});
    } else if (line.rfind("  default: ", 0) == 0) {
      keys.back().fallback = line.substr(11);
    } else if (line.rfind("  default (derived): ", 0) == 0) {
      keys.back().fallback = "derived";
    } else if (line.rfind("  ", 0) == 0 && line.find("(not physics)") != std::string::npos) {
      keys.back().physics = false;
    }
  }
  return keys;
}

std::set<std::string> names(const std::vector<SchemaKey>& keys) {
  std::set<std::string> out;
  for (const SchemaKey& k : keys) out.insert(k.name);
  return out;
}

std::set<std::string> keys_of(const toml::table& t) {
  std::set<std::string> out;
  for (auto&& [k, v] : t)
    if (!v.is_table()) out.insert(std::string(k.str()));
  return out;
}

// Minus the keys every wall has: the keys of the wall's type.
std::set<std::string> without(std::set<std::string> a, const std::set<std::string>& b) {
  for (const std::string& k : b) a.erase(k);
  return a;
}

// The resolved deck's key set of every table it writes, named as the reference names them.
std::map<std::string, std::set<std::string>> resolved_tables(const Scene& s) {
  const toml::table root = toml::parse(s.resolved_toml);
  std::map<std::string, std::set<std::string>> out;
  const std::set<std::string> common = names(schema_keys("wall"));
  for (auto&& [k, v] : root) {
    const std::string name(k.str());
    if (const toml::table* t = v.as_table()) {
      out[name] = keys_of(*t);
      if (const toml::table* sub = (*t)["rolling"].as_table())
        out[name + ".rolling"] = keys_of(*sub);
    } else if (const toml::array* a = v.as_array()) {
      for (const toml::node& e : *a) {
        const toml::table& t = *e.as_table();
        if (name == "wall") {
          const std::string type = t["type"].value_or(std::string());
          out["wall"] = keys_of(t);
          out["wall:" + type] = without(keys_of(t), common);
          out["wall"] = without(out["wall"], out["wall:" + type]);
        } else { // the union over the tables (allow_overlap is written only when set)
          const std::set<std::string> k = keys_of(t);
          out[name].insert(k.begin(), k.end());
        }
      }
    }
  }
  return out;
}

// bed.toml has a cylinder, a plane and a slot feed; hopper.toml a cone and a circle feed.
TEST(Schema, TheResolvedDeckWritesExactlyTheDeclaredKeysOfEveryTable) {
  std::set<std::string> seen;
  for (const char* deck : {"bed.toml", "hopper.toml"}) {
    // allow_overlap is written only when set.
    const std::vector<std::string> sets =
        std::string(deck) == "bed.toml" ? std::vector<std::string>{"particle[0].allow_overlap=true"}
                                        : std::vector<std::string>{};
    const Scene s = read_deck(kDeckDir + "/good/" + deck, sets);
    for (const auto& [table, written] : resolved_tables(s)) {
      std::set<std::string> declared = names(schema_keys(table));
      if (table == "contact") // cn and restitution are alternatives: one is written
        declared.erase(s.contact.restitution > 0 ? "cn" : "restitution");
      if (table == "feed") { // less the size keys of the other inlet shape
        if (s.feed.shape == InletShape::Circle)
          declared.erase("length"), declared.erase("width");
        else
          declared.erase("diameter");
      }
      EXPECT_EQ(written, declared) << deck << ": [" << table << "]";
      seen.insert(table);
    }
  }
  // Every table of the reference was checked, but [init] (it needs a state file: test_init).
  for (const std::string& table : deck_reference_tables())
    if (table != "init") EXPECT_TRUE(seen.count(table)) << table << " never written";
}

// A deck with only the required keys: each key the reference gives a default for is written
// back with that value, exactly as the reference prints it.
TEST(Schema, EveryStatedDefaultIsTheValueTheReaderGives) {
  const std::string deck = R"(
[domain]
lo = [-0.1, -0.1, 0.0]
hi = [0.1, 0.1, 0.5]
[[species]]
name = "a"
diameter = 0.004
density = 900.0
youngs_modulus = 1e7
poisson_ratio = 0.3
feed_fraction = 1.0
[[wall]]
type = "cone"
bottom_center = [0.0, 0.0, 0.0]
bottom_radius = 0.01
top_radius = 0.09
height = 0.2
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[wall]]
type = "cylinder"
bottom_center = [0.0, 0.0, 0.0]
radius = 0.095
height = 0.45
[feed]
shape = "circle"
center = [0.0, 0.0, 0.3]
diameter = 0.02
region_height = 0.02
mass_rate = 0.01
target_count = 10
[pack]
count = 5
lo = [-0.02, -0.02, 0.05]
hi = [0.02, 0.02, 0.1]
[[particle]]
species = "a"
position = [0.0, 0.0, 0.2]
[time]
duration = 0.01
)";
  const Scene s = parse_deck(deck, "minimal.toml");
  const toml::table root = toml::parse(s.resolved_toml);
  int checked = 0;
  for (const std::string& table : deck_reference_tables()) {
    if (table == "init" || table == "particle") continue; // no defaults the writer shows
    const toml::table* t = nullptr;
    if (table.rfind("wall", 0) == 0) {
      const std::string type = table == "wall" ? "cone" : table.substr(5);
      for (const toml::node& w : *root["wall"].as_array())
        if (w.as_table()->get("type")->value_or(std::string()) == type) t = w.as_table();
    } else if (table == "species") {
      t = root["species"].as_array()->get(0)->as_table();
    } else if (table == "contact.rolling") {
      t = root["contact"]["rolling"].as_table();
    } else {
      t = root[table].as_table();
    }
    ASSERT_NE(t, nullptr) << table;
    for (const SchemaKey& k : schema_keys(table)) {
      if (k.fallback.size() < 2 || k.fallback.front() != '`') continue; // required or derived
      if (table == "feed" && k.name == "target_count") continue;        // the deck sets it
      const std::string value = k.fallback.substr(1, k.fallback.find('`', 1) - 1);
      const toml::node* node = t->get(k.name);
      ASSERT_NE(node, nullptr) << table << "." << k.name;
      std::ostringstream written;
      written << toml::node_view<const toml::node>(node);
      const toml::table expected = toml::parse("x = " + value);
      std::ostringstream stated;
      stated << toml::node_view<const toml::node>(expected.get("x"));
      EXPECT_EQ(written.str(), stated.str()) << table << "." << k.name;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

// A scene built in code gets the contact law a deck gets by default.
TEST(Schema, ContactDefaultsOfCodeBuiltScenesAreTheDecks) {
  const Scene s = read_deck(kDeckDir + "/good/hopper.toml", {});
  const toml::table deck = toml::parse_file(kDeckDir + "/good/hopper.toml");
  const ContactSpec code{};
  const ContactSpec& from_deck = s.contact;
  // hopper.toml sets some contact keys; compare only those it leaves to the defaults.
  const toml::table* c = deck["contact"].as_table();
  const toml::table* r = c ? (*c)["rolling"].as_table() : nullptr;
  const auto given = [&](const toml::table* t, const char* k) { return t && t->contains(k); };
  if (!given(c, "mu_pp")) EXPECT_EQ(from_deck.mu_pp, code.mu_pp);
  if (!given(c, "normal")) EXPECT_EQ(from_deck.normal, code.normal);
  if (!given(c, "cn")) EXPECT_EQ(from_deck.cn, code.cn);
  if (!given(c, "damping_root")) EXPECT_EQ(from_deck.damping_root, code.damping_root);
  if (!given(c, "clamp_normal")) EXPECT_EQ(from_deck.clamp_normal, code.clamp_normal);
  if (!given(c, "tangential")) EXPECT_EQ(from_deck.tangential, code.tangential);
  if (!given(c, "ct")) EXPECT_EQ(from_deck.ct, code.ct);
  if (!given(c, "mu_pw")) EXPECT_EQ(from_deck.mu_pw, code.mu_pw);
  if (!given(c, "rescale_history")) EXPECT_EQ(from_deck.rescale_history, code.rescale_history);
  if (!given(c, "friction_normal")) EXPECT_EQ(from_deck.friction_normal, code.friction_normal);
  if (!given(c, "wall_material")) EXPECT_EQ(from_deck.wall_material, code.wall_material);
  if (!given(c, "wall_arm")) EXPECT_EQ(from_deck.wall_arm, code.wall_arm);
  if (!given(r, "model")) EXPECT_EQ(from_deck.rolling, code.rolling);
  if (!given(r, "coefficient_pp"))
    EXPECT_EQ(from_deck.rolling_coefficient_pp, code.rolling_coefficient_pp);
  if (!given(r, "coefficient_pw"))
    EXPECT_EQ(from_deck.rolling_coefficient_pw, code.rolling_coefficient_pw);
  if (!given(r, "pair_rule")) EXPECT_EQ(from_deck.rolling_pair_rule, code.rolling_pair_rule);
  if (!given(r, "normal_force")) EXPECT_EQ(from_deck.rolling_normal, code.rolling_normal);
  if (!given(r, "remove_twist"))
    EXPECT_EQ(from_deck.rolling_remove_twist, code.rolling_remove_twist);
}

// Every declared key can be set with --set (with the value the resolved deck holds, so the
// deck stays valid) and an undeclared one cannot.
TEST(Schema, SetAcceptsEveryDeclaredKeyAndNoOther) {
  const std::string deck = kDeckDir + "/good/bed.toml";
  const Scene s = read_deck(deck);
  const toml::table root = toml::parse(s.resolved_toml);
  int accepted = 0;
  for (const std::string& table : deck_reference_tables()) {
    if (table == "init" || table == "wall:cone") continue; // bed.toml has neither
    std::string prefix = table + ".";
    const toml::table* t = nullptr;
    if (table == "species" || table == "particle") {
      prefix = table + "[0].";
      t = root[table].as_array()->get(0)->as_table();
    } else if (table.rfind("wall", 0) == 0) {
      const std::size_t i = table == "wall:plane" ? 1 : 0; // tube (cylinder), then tilted
      prefix = "wall[" + std::to_string(i) + "].";
      t = root["wall"].as_array()->get(i)->as_table();
    } else {
      t = table == "contact.rolling" ? root["contact"]["rolling"].as_table()
                                     : root[table].as_table();
    }
    for (const SchemaKey& k : schema_keys(table)) {
      const toml::node* node = t->get(k.name);
      if (!node) continue; // written only when set (particle.allow_overlap)
      std::ostringstream value;
      value << toml::node_view<const toml::node>(node);
      std::string set = prefix + k.name + "=" + value.str();
      if (table == "time" && k.name == "dt") set = "time.dt=1e-5";
      try {
        read_deck(deck, {set});
        ++accepted;
      } catch (const DeckError& e) {
        ADD_FAILURE() << "--set " << set << ": " << e.what();
      }
    }
    try {
      read_deck(deck, {prefix + "no_such_key=1"});
      ADD_FAILURE() << prefix << "no_such_key accepted";
    } catch (const DeckError& e) {
      EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(accepted, 70);
}

// The keys declared outside the physics are exactly the ones a resume may change: changing
// one keeps the fingerprint, changing any other key changes it.
TEST(Schema, TheFingerprintLeavesOutExactlyTheKeysDeclaredNotPhysics) {
  const std::string deck = kDeckDir + "/good/bed.toml";
  const std::string base = physics_fingerprint(read_deck(deck).resolved_toml);
  struct Change {
    std::string set;
    bool physics;
  };
  const std::vector<Change> changes{{"time.duration=3.0", false},
                                    {"output.progress_interval=5.0", false},
                                    {"output.snapshot_forces=true", false},
                                    {"checkpoint.interval=0.25", false},
                                    {"balance.method=\"sfc\"", false},
                                    {"balance.threshold=1.5", false},
                                    {"contact.cn=0.2", true},
                                    {"time.dt=2e-5", true},
                                    {"neighbor.skin=0.0015", true},
                                    {"species[0].density=2400.0", true},
                                    {"run.seed=7", true},
                                    {"feed.mass_rate=0.03", true}};
  for (const Change& c : changes) {
    const std::string key = c.set.substr(0, c.set.find('='));
    const std::string table = key.substr(0, key.find_last_of('.'));
    const std::string name = key.substr(key.find_last_of('.') + 1);
    const std::string clean = table.substr(0, table.find('['));
    bool declared_physics = true;
    for (const SchemaKey& k : schema_keys(clean))
      if (k.name == name) declared_physics = k.physics;
    EXPECT_EQ(declared_physics, c.physics) << key;
    const std::string changed = physics_fingerprint(read_deck(deck, {c.set}).resolved_toml);
    EXPECT_EQ(changed != base, c.physics) << c.set;
  }
}

} // namespace
} // namespace segdem
