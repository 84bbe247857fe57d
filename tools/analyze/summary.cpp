#include "summary.hpp"

#include "segdem/io/json.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace segdem::analyze {

namespace {

class Object {
public:
  explicit Object(int indent) : indent_(indent) {}
  Object& raw(const std::string& key, const std::string& value) {
    items_.push_back(json_string(key) + ": " + value);
    return *this;
  }
  Object& str(const std::string& key, const std::string& v) { return raw(key, json_string(v)); }
  Object& num(const std::string& key, double v) { return raw(key, json_number(v)); }
  Object& integer(const std::string& key, std::int64_t v) { return raw(key, std::to_string(v)); }
  Object& boolean(const std::string& key, bool v) { return raw(key, v ? "true" : "false"); }
  std::string text() const {
    const std::string pad(static_cast<std::size_t>(indent_ + 2), ' ');
    std::string out = "{\n";
    for (std::size_t i = 0; i < items_.size(); ++i)
      out += pad + items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
    return out + std::string(static_cast<std::size_t>(indent_), ' ') + "}";
  }

private:
  int indent_;
  std::vector<std::string> items_;
};

std::string per_species(const std::vector<std::string>& names, const std::vector<double>& v,
                        int indent) {
  Object o(indent);
  for (std::size_t s = 0; s < names.size() && s < v.size(); ++s) o.num(names[s], v[s]);
  return o.text();
}

} // namespace

std::string summary_json(const SummaryInput& in) {
  const AnalysisContext& ctx = *in.ctx;
  const Scene& sc = ctx.scene;
  const AnalysisOptions& opt = ctx.options;
  const Frame& fin = *in.final_frame;
  const BedFigures& b = in.final_bed;

  Object params(2);
  params.num("gap", opt.gap)
      .num("v_still_m_per_s", opt.v_still)
      .integer("layers", opt.layers)
      .integer("annuli", opt.annuli)
      .num("lacey_cell_m", opt.lacey_cell)
      .integer("lacey_min_particles", opt.lacey_min)
      .num("velocity_field_bin_m", opt.field_bin);

  Object deck(2);
  deck.str("name", sc.name)
      .num("mu_pp", sc.contact.mu_pp)
      .num("mu_pw", sc.contact.mu_pw)
      .num("rolling_coefficient_pp", sc.contact.rolling_coefficient_pp)
      .num("rolling_coefficient_pw", sc.contact.rolling_coefficient_pw)
      .raw("rolling",
           json_string(sc.contact.rolling == RollingModel::Off ? "off" : "constant_torque"));
  std::vector<double> fractions, diameters;
  std::vector<std::string> names;
  for (const SpeciesSpec& s : sc.species) {
    names.push_back(s.name);
    fractions.push_back(s.feed_fraction);
    diameters.push_back(s.diameter);
  }
  deck.raw("feed_fraction", per_species(names, fractions, 4))
      .raw("diameter_m", per_species(names, diameters, 4));

  Object mixture(2);
  if (ctx.mixture) {
    const BinaryMixture& m = *ctx.mixture;
    mixture.str("small", names[static_cast<std::size_t>(m.small)])
        .str("large", names[static_cast<std::size_t>(m.large)])
        .num("chi", m.P)
        .str("concentration", "small-particle solid volume fraction");
  } else {
    mixture.raw("small", "null").str("why_no_indices", ctx.mixture_why);
  }

  Object ref(2);
  ref.boolean("measured", ctx.reference.measured);
  if (ctx.reference.measured)
    ref.str("source", ctx.reference.source)
        .integer("n_sampled", ctx.reference.n)
        .num("s2", ctx.reference.s2)
        .num("unlike", ctx.reference.unlike);
  else
    ref.str("note", "no --reference given: psmi and unlike_ratio are empty; psmi_poole uses "
                    "Poole's random variance, which ignores the size bias of contacts");

  Object fin_o(2);
  fin_o.str("frame", fin.label)
      .str("source", fin.source)
      .integer("step", fin.step)
      .num("time_s", fin.time)
      .integer("n", b.n)
      .raw("mean_cn_particle", per_species(fin.species_names, b.mean_cn_particle, 4))
      .raw("mean_cn_wall", per_species(fin.species_names, b.mean_cn_wall, 4))
      .integer("cn_file_mismatch", b.cn_mismatch)
      .integer("n_beyond_wall", b.n_beyond_wall);
  if (ctx.mixture)
    fin_o.integer("n_sampled", b.n_sampled)
        .integer("n_excluded_moving", b.n_moving)
        .integer("n_excluded_no_contact", b.n_no_contact)
        .num("psmi", b.mixing.psmi)
        .num("psmi_poole", b.mixing.psmi_poole)
        .num("unlike", b.mixing.unlike)
        .num("unlike_ratio", b.mixing.unlike_ratio)
        .num("lacey", b.lacey.index)
        .integer("lacey_cells_used", b.lacey.cells_used)
        .integer("lacey_cells_dropped", b.lacey.cells_dropped)
        .num("segregation", b.segregation)
        .num("c_centre_over_chi", b.c_centre_over_chi)
        .num("c_wall_over_chi", b.c_wall_over_chi);

  Object tables(2);
  for (const auto* list : {&frame_tables(), &run_tables()})
    for (const TableInfo& t : *list) tables.str(std::string(t.name) + ".csv", t.what);

  std::string warnings = "[";
  for (std::size_t i = 0; i < in.warnings.size(); ++i)
    warnings += (i ? ", " : "") + json_string(in.warnings[i]);
  warnings += "]";

  Object top(0);
  top.str("format", "segdem-analysis")
      .integer("format_version", 1)
      .str("input", in.source->path)
      .integer("frames", static_cast<std::int64_t>(in.source->frames()))
      .str("geometry", ctx.geometry.describe())
      .str("segregation_definition",
           "solid-volume-weighted standard deviation of c over the annuli of the whole resting "
           "bed, divided by sqrt(cbar (1 - cbar)): 0 = same composition everywhere, 1 = every "
           "annulus of one species")
      .raw("parameters", params.text())
      .raw("deck", deck.text())
      .raw("mixture", mixture.text())
      .raw("reference", ref.text())
      .raw("final", fin_o.text())
      .integer("tracked_particles", static_cast<std::int64_t>(in.tracked))
      .raw("tables", tables.text())
      .raw("warnings", warnings);
  return top.text() + "\n";
}

} // namespace segdem::analyze
