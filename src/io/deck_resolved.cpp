// The resolved deck: the Scene written back as TOML with every default filled in, in the order
// of the deck reference, so that a log or a snapshot says exactly what was run.
#include "deck_internal.hpp"
#include "deck_keys.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace segdem::deck {

namespace {

void write_particles(Writer& w, const Scene& s) {
  for (const ParticleSpec& p : s.particles) {
    w.section("[[particle]]");
    w.key("species", toml_string(s.species[static_cast<std::size_t>(p.species)].name));
    write_keys(w, particle_table_keys(), p);
  }
}

void write_walls(Writer& w, const Scene& s) {
  for (const WallSpec& wall : s.walls) {
    w.section("[[wall]]");
    write_keys(w, wall_table_keys(), wall);
    std::visit([&w](const auto& shape) { write_keys(w, shape_keys(shape), shape); }, wall.shape);
  }
}

// One comment line, whatever the text holds.
std::string comment(std::string_view text) {
  std::string line = "# ";
  for (const char c : text) line += c == '\n' || c == '\r' ? ' ' : c;
  return line + "\n";
}

std::string header(const Context& ctx) {
  std::string h = "# segdem resolved deck: every default filled in, SI units\n";
  h += comment("source: " + ctx.file());
  for (const Override& o : ctx.overrides()) h += comment("override: " + o.text);
  return h + "\n";
}

} // namespace

// In the order of the deck reference (sections()); the feed, pack and init only when on.
std::string resolved_toml(const Scene& scene, const Context& ctx) {
  Writer w;
  w.section("[run]");
  write_keys(w, run_keys(), scene);
  w.section("[domain]");
  write_keys(w, domain_keys(), scene);
  w.section("[gravity]");
  write_keys(w, gravity_keys(), scene);
  for (const SpeciesSpec& sp : scene.species) {
    w.section("[[species]]");
    write_keys(w, species_table_keys(), sp);
  }
  w.section("[contact]");
  write_keys(w, contact_table_keys(), scene.contact);
  w.section("[contact.rolling]");
  write_keys(w, rolling_table_keys(), scene.contact);
  write_walls(w, scene);
  if (scene.feed.enabled) {
    w.section("[feed]");
    write_keys(w, feed_table_keys(), scene.feed, name_of(kInletShapes, scene.feed.shape));
  }
  if (scene.pack.enabled) {
    w.section("[pack]");
    write_keys(w, pack_table_keys(), scene.pack);
  }
  if (scene.init.enabled) {
    w.section("[init]");
    write_keys(w, init_table_keys(), scene.init);
  }
  write_particles(w, scene);
  w.section("[time]");
  write_keys(w, time_table_keys(), scene.time);
  w.section("[neighbor]");
  write_keys(w, neighbor_table_keys(), scene.neighbor);
  w.section("[output]");
  write_keys(w, output_table_keys(), scene.output);
  w.section("[checkpoint]");
  write_keys(w, checkpoint_table_keys(), scene.checkpoint);
  w.section("[balance]");
  write_keys(w, balance_table_keys(), scene.balance);
  return header(ctx) + w.str();
}

} // namespace segdem::deck
