// The resolved deck: the Scene written back as TOML with every default filled in, in the order
// of the deck reference, so that a log or a snapshot says exactly what was run.
#include "deck_internal.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace segdem::deck {

namespace {

// A TOML float that reads back as the same double ("3.0", not "3", which is an integer).
std::string number(double x) {
  std::string s = shortest(x);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string vector(const Vec3& v) {
  std::string s = "[";
  s += number(v.x()) + ", " + number(v.y()) + ", " + number(v.z());
  return s + "]";
}

std::string boolean(bool b) {
  return b ? "true" : "false";
}

std::string string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

template <class E, std::size_t N>
std::string choice(const std::array<Choice<E>, N>& choices, E value) {
  return string(name_of(choices, value));
}

class Writer {
public:
  void section(std::string_view header) {
    if (out_.tellp() > 0) out_ << '\n';
    out_ << header << '\n';
  }
  void key(std::string_view k, const std::string& value, std::string_view comment = {}) {
    out_ << k << " = " << value;
    if (!comment.empty()) out_ << " # " << comment;
    out_ << '\n';
  }
  std::string str() const { return out_.str(); }

private:
  std::ostringstream out_;
};

void write_run(Writer& w, const Scene& s) {
  w.section("[run]");
  w.key("name", string(s.name));
  w.key("seed", std::to_string(s.seed));
  w.section("[domain]");
  w.key("lo", vector(s.domain_lo));
  w.key("hi", vector(s.domain_hi));
  w.section("[gravity]");
  w.key("g", vector(s.gravity));
}

void write_species(Writer& w, const Scene& s) {
  for (const SpeciesSpec& sp : s.species) {
    w.section("[[species]]");
    w.key("name", string(sp.name));
    w.key("diameter", number(sp.diameter));
    w.key("density", number(sp.density));
    w.key("youngs_modulus", number(sp.youngs_modulus));
    w.key("poisson_ratio", number(sp.poisson_ratio));
    w.key("feed_fraction", number(sp.feed_fraction));
  }
}

void write_contact(Writer& w, const ContactSpec& c) {
  w.section("[contact]");
  w.key("normal", choice(kNormalModels, c.normal));
  w.key("cn", number(c.cn));
  w.key("damping_root", std::to_string(c.damping_root));
  w.key("clamp_normal", boolean(c.clamp_normal));
  w.key("tangential", choice(kTangentialModels, c.tangential));
  w.key("ct", number(c.ct));
  w.key("mu_pp", number(c.mu_pp));
  w.key("mu_pw", number(c.mu_pw));
  w.key("rescale_history", boolean(c.rescale_history));
  w.key("friction_normal", choice(kFrictionNormals, c.friction_normal));
  w.key("wall_material", choice(kWallMaterials, c.wall_material));
  w.key("wall_arm", choice(kWallArms, c.wall_arm));
  w.section("[contact.rolling]");
  w.key("model", choice(kRollingModels, c.rolling));
  w.key("coefficient_pp", number(c.rolling_coefficient_pp));
  w.key("coefficient_pw", number(c.rolling_coefficient_pw));
  w.key("pair_rule", choice(kRollingPairRules, c.rolling_pair_rule));
  w.key("normal_force", choice(kFrictionNormals, c.rolling_normal));
  w.key("remove_twist", boolean(c.rolling_remove_twist));
}

void write_shape(Writer& w, const PlaneWall& p) {
  w.key("type", string("plane"));
  w.key("point", vector(p.point));
  w.key("normal", vector(p.normal));
  w.key("inner_radius", number(p.inner_radius));
  w.key("outer_radius", number(p.outer_radius));
}

void write_shape(Writer& w, const ConeWall& c) {
  w.key("type", string("cone"));
  w.key("bottom_center", vector(c.bottom_center));
  w.key("axis", vector(c.axis));
  w.key("bottom_radius", number(c.bottom_radius));
  w.key("top_radius", number(c.top_radius));
  w.key("height", number(c.height));
}

void write_shape(Writer& w, const CylinderWall& c) {
  w.key("type", string("cylinder"));
  w.key("bottom_center", vector(c.bottom_center));
  w.key("axis", vector(c.axis));
  w.key("radius", number(c.radius));
  w.key("height", number(c.height));
}

void write_walls(Writer& w, const Scene& s) {
  for (const WallSpec& wall : s.walls) {
    w.section("[[wall]]");
    w.key("name", string(wall.name));
    std::visit([&w](const auto& shape) { write_shape(w, shape); }, wall.shape);
  }
}

void write_feed(Writer& w, const FeedSpec& f) {
  if (!f.enabled) return;
  w.section("[feed]");
  w.key("shape", choice(kInletShapes, f.shape));
  w.key("center", vector(f.center));
  if (f.shape == InletShape::Circle) {
    w.key("diameter", number(f.diameter));
  } else {
    w.key("length", number(f.length));
    w.key("width", number(f.width));
  }
  w.key("region_height", number(f.region_height));
  w.key("mass_rate", number(f.mass_rate));
  w.key("velocity", vector(f.velocity));
  w.key("start_time", number(f.start_time));
  w.key("interval", number(f.interval));
  w.key("target_count", std::to_string(f.target_count));
  w.key("target_mass", number(f.target_mass));
  w.key("max_attempts", std::to_string(f.max_attempts));
}

void write_pack(Writer& w, const PackSpec& p) {
  if (!p.enabled) return;
  w.section("[pack]");
  w.key("count", std::to_string(p.count));
  w.key("lo", vector(p.lo));
  w.key("hi", vector(p.hi));
  w.key("max_attempts", std::to_string(p.max_attempts));
  w.key("velocity", vector(p.velocity));
}

// The path as resolved (absolute), so the resolved deck reads the same file from anywhere; the
// hash pins the content (the physics fingerprint includes it, not the path).
void write_init(Writer& w, const InitSpec& init) {
  if (!init.enabled) return;
  w.section("[init]");
  std::string written = init.from;
  std::replace_if(
      written.begin(), written.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  w.key("from", string(init.path), "as written: " + written);
  w.key("sha256", string(init.sha256),
        std::to_string(init.particles.size()) + " particles, step " + std::to_string(init.step));
}

void write_particles(Writer& w, const Scene& s) {
  for (const ParticleSpec& p : s.particles) {
    w.section("[[particle]]");
    w.key("species", string(s.species[static_cast<std::size_t>(p.species)].name));
    w.key("position", vector(p.position));
    w.key("velocity", vector(p.velocity));
    w.key("omega", vector(p.omega));
    if (p.allow_overlap) w.key("allow_overlap", "true"); // written only when set
  }
}

void write_time(Writer& w, const Scene& s) {
  const TimeSpec& t = s.time;
  w.section("[time]");
  if (t.dt_auto)
    w.key("dt", string("auto"), "resolved: " + shortest(t.dt) + " s");
  else
    w.key("dt", number(t.dt));
  w.key("rayleigh_fraction", number(t.rayleigh_fraction));
  w.key("duration", number(t.duration));
  w.key("allow_large_dt", boolean(t.allow_large_dt));
  w.section("[neighbor]");
  w.key("skin", number(s.neighbor.skin));
  w.key("cell_size", number(s.neighbor.cell_size),
        s.neighbor.cell_size == 0 ? "automatic: largest diameter + skin" : "");
  w.section("[output]");
  w.key("progress_interval", number(s.output.progress_interval));
  w.key("final_state", boolean(s.output.final_state));
  w.key("snapshot_interval", number(s.output.snapshot_interval));
  w.key("snapshot_forces", boolean(s.output.snapshot_forces));
  w.section("[checkpoint]");
  w.key("interval", number(s.checkpoint.interval));
  w.key("wall_interval", number(s.checkpoint.wall_interval));
  w.section("[balance]");
  w.key("method", choice(kBalanceMethods, s.balance.method));
  w.key("threshold", number(s.balance.threshold));
  w.key("check_every", std::to_string(s.balance.check_every));
  w.key("min_interval", std::to_string(s.balance.min_interval));
  w.key("cost_check", boolean(s.balance.cost_check));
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

std::string resolved_toml(const Scene& scene, const Context& ctx) {
  Writer w;
  write_run(w, scene);
  write_species(w, scene);
  write_contact(w, scene.contact);
  write_walls(w, scene);
  write_feed(w, scene.feed);
  write_pack(w, scene.pack);
  write_init(w, scene.init);
  write_particles(w, scene);
  write_time(w, scene);
  return header(ctx) + w.str();
}

} // namespace segdem::deck
