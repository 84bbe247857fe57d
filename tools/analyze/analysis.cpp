#include "analysis.hpp"

#include "csv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace segdem::analyze {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(double a, double b) {
  return b != 0 ? a / b : kNaN;
}

// The frame columns every per-frame row starts with.
CsvRow frame_row(const Frame& f) {
  CsvRow r;
  r << f.label << f.step << f.time;
  return r;
}

// Equal bins of [lo, hi]; a value at hi (or beyond) falls in the last one.
struct Bins {
  double lo = 0, hi = 1;
  int count = 1;
  int of(double x) const {
    if (hi <= lo) return 0;
    const int k = static_cast<int>(std::floor((x - lo) / (hi - lo) * count));
    return std::clamp(k, 0, count - 1);
  }
  double edge(int k) const { return lo + (hi - lo) * k / count; }
};

// Where each particle sits: height, distance from the axis, r / R(h).
struct Placement {
  std::vector<double> h, r, xi; // xi clamped to 1 for binning
  std::int64_t beyond = 0;      // particles with r / R > 1: outside the vessel model
};
Placement place(const Frame& f, const HopperGeometry& g) {
  Placement p;
  for (const Vec3& x : f.x) {
    const double xi = g.xi(x);
    p.h.push_back(g.height(x));
    p.r.push_back(g.radial(x));
    p.xi.push_back(std::min(xi, 1.0));
    if (xi > 1 + 1e-9) ++p.beyond;
  }
  return p;
}

void coordination_rows(const Frame& f, const ContactGraph& g, int n_species, FrameResult& out) {
  std::string& summary = out.rows["coordination"];
  std::string& hist = out.rows["cn_histogram"];
  out.bed.mean_cn_particle.assign(static_cast<std::size_t>(n_species), kNaN);
  out.bed.mean_cn_wall.assign(static_cast<std::size_t>(n_species), kNaN);
  for (int s = 0; s < n_species; ++s) {
    std::int64_t n = 0, sum_p = 0, sum_w = 0, mismatch = 0;
    std::vector<std::array<std::int64_t, 3>> counts; // [cn] -> particle, wall, total
    auto bump = [&](std::size_t cn, int which) {
      if (counts.size() <= cn) counts.resize(cn + 1, {0, 0, 0});
      ++counts[cn][static_cast<std::size_t>(which)];
    };
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.species[i] != s) continue;
      const int cp = g.particle_cn(i), cw = g.walls[i];
      ++n;
      sum_p += cp;
      sum_w += cw;
      if (cp + cw != f.coordination[i]) ++mismatch;
      bump(static_cast<std::size_t>(cp), 0);
      bump(static_cast<std::size_t>(cw), 1);
      bump(static_cast<std::size_t>(cp + cw), 2);
    }
    out.bed.cn_mismatch += mismatch;
    const double mp = n ? static_cast<double>(sum_p) / n : kNaN;
    const double mw = n ? static_cast<double>(sum_w) / n : kNaN;
    out.bed.mean_cn_particle[static_cast<std::size_t>(s)] = mp;
    out.bed.mean_cn_wall[static_cast<std::size_t>(s)] = mw;
    summary += (frame_row(f) << f.species_names[static_cast<std::size_t>(s)] << n << mp << mw
                             << (n ? mp + mw : kNaN) << mismatch)
                   .line();
    for (std::size_t cn = 0; cn < counts.size(); ++cn)
      hist += (frame_row(f) << f.species_names[static_cast<std::size_t>(s)] << cn << counts[cn][0]
                            << counts[cn][1] << counts[cn][2])
                  .line();
  }
}

void velocity_rows(const Frame& f, const Placement& p, const AnalysisContext& ctx,
                   FrameResult& out) {
  const HopperGeometry& g = ctx.geometry;
  const double bin = ctx.options.field_bin;
  std::string& stats = out.rows["velocity"];
  std::string& field = out.rows["velocity_field"];
  for (std::size_t s = 0; s < f.species_names.size(); ++s) {
    std::int64_t n = 0, moving = 0;
    double speed = 0, vr = 0, vz = 0, vmax = 0;
    struct Cell {
      std::int64_t n = 0;
      double speed = 0, vr = 0, vz = 0;
    };
    std::map<std::pair<std::int64_t, std::int64_t>, Cell> cells; // (r bin, h bin)
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.species[i] != static_cast<SpeciesIndex>(s)) continue;
      const double sp = f.v[i].norm();
      const double radial = f.v[i].dot(g.outward(f.x[i])), vertical = f.v[i].dot(g.axis());
      ++n;
      if (sp > ctx.options.v_still) ++moving;
      speed += sp;
      vr += radial;
      vz += vertical;
      vmax = std::max(vmax, sp);
      Cell& c = cells[{static_cast<std::int64_t>(std::floor(p.r[i] / bin)),
                       static_cast<std::int64_t>(std::floor(p.h[i] / bin))}];
      ++c.n;
      c.speed += sp;
      c.vr += radial;
      c.vz += vertical;
    }
    const double dn = static_cast<double>(n);
    stats += (frame_row(f) << f.species_names[s] << n << moving << ratio(speed, dn) << ratio(vr, dn)
                           << ratio(vz, dn) << (n ? vmax : kNaN))
                 .line();
    for (const auto& [key, c] : cells) {
      const double cn = static_cast<double>(c.n);
      field += (frame_row(f) << f.species_names[s] << key.first * bin << (key.first + 1) * bin
                             << key.second * bin << (key.second + 1) * bin << c.n << c.speed / cn
                             << c.vr / cn << c.vz / cn)
                   .line();
    }
  }
}

// The mixing tables of a binary mixture: bed-wide, per layer, per annulus, and c(r) per layer.
void mixing_rows(const Frame& f, const ContactGraph& g, const Placement& p,
                 const AnalysisContext& ctx, FrameResult& out) {
  const BinaryMixture& m = *ctx.mixture;
  const AnalysisOptions& o = ctx.options;
  const BedSelection bed = select_bed(f, g, o.v_still);
  const ParticleSamples smp = particle_samples(f, g, m);
  BedFigures& b = out.bed;
  b.n_moving = bed.n_moving;
  b.n_no_contact = bed.n_no_contact;

  Bins layers{0, 0, o.layers}, annuli{0, 1, o.annuli};
  bool any_resting = false;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!bed.resting[i]) continue;
    layers.lo = any_resting ? std::min(layers.lo, p.h[i]) : p.h[i];
    layers.hi = any_resting ? std::max(layers.hi, p.h[i]) : p.h[i];
    any_resting = true;
  }
  MixingSums whole;
  std::vector<MixingSums> by_layer(static_cast<std::size_t>(o.layers));
  std::vector<MixingSums> by_annulus(static_cast<std::size_t>(o.annuli));
  // Solid volumes of small and large particles per (layer, annulus); the last layer row is the
  // whole bed.
  const std::size_t nl = static_cast<std::size_t>(o.layers),
                    na = static_cast<std::size_t>(o.annuli);
  std::vector<double> v_small((nl + 1) * na, 0), v_large((nl + 1) * na, 0);
  std::vector<std::int64_t> n_small((nl + 1) * na, 0), n_large((nl + 1) * na, 0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!bed.resting[i]) continue;
    const std::size_t l = static_cast<std::size_t>(layers.of(p.h[i]));
    const std::size_t a = static_cast<std::size_t>(annuli.of(p.xi[i]));
    const double vol = sphere_volume(f.radius[i]);
    for (std::size_t row : {l, nl}) {
      if (f.species[i] == m.small) {
        v_small[row * na + a] += vol;
        ++n_small[row * na + a];
      } else {
        v_large[row * na + a] += vol;
        ++n_large[row * na + a];
      }
    }
    if (!bed.sampled[i]) continue;
    whole.add(smp.c[i], vol, smp.volume[i], smp.unlike[i], m.P);
    by_layer[l].add(smp.c[i], vol, smp.volume[i], smp.unlike[i], m.P);
    by_annulus[a].add(smp.c[i], vol, smp.volume[i], smp.unlike[i], m.P);
  }
  b.n_sampled = whole.n;
  b.mixing = mixing_values(whole, m, ctx.reference);
  b.lacey = lacey_index(f, bed.resting, m, ctx.scene.domain_lo, o.lacey_cell, o.lacey_min);
  const std::vector<double> vs_all(v_small.begin() + static_cast<std::ptrdiff_t>(nl * na),
                                   v_small.end());
  const std::vector<double> vl_all(v_large.begin() + static_cast<std::ptrdiff_t>(nl * na),
                                   v_large.end());
  b.segregation = segregation_spread(vs_all, vl_all);
  auto conc = [&](std::size_t k) { return ratio(v_small[k], v_small[k] + v_large[k]); };
  b.c_centre_over_chi = conc(nl * na) / m.P;
  b.c_wall_over_chi = conc(nl * na + na - 1) / m.P;

  out.rows["mixing_bed"] +=
      (frame_row(f) << b.n << b.n_sampled << b.n_moving << b.n_no_contact << b.mixing.psmi
                    << b.mixing.psmi_poole << b.mixing.unlike << b.mixing.unlike_ratio
                    << b.lacey.index << b.lacey.cell << b.lacey.cells_used << b.lacey.cells_dropped
                    << b.segregation << b.c_centre_over_chi << b.c_wall_over_chi)
          .line();
  if (!any_resting) return; // an empty bed: no layers to report
  // physics.md 4.1: bins of fewer than ~50 samples are noise; they are flagged, not merged, so
  // every run keeps the same bins.
  constexpr std::int64_t kFewSamples = 50;
  auto mix_fields = [&](CsvRow& r, const MixingSums& s) {
    const MixingValues v = mixing_values(s, m, ctx.reference);
    r << v.n << v.psmi << v.psmi_poole << v.unlike << v.unlike_ratio << int(v.n < kFewSamples);
  };
  for (int l = 0; l < o.layers; ++l) {
    CsvRow r = frame_row(f);
    r << l << layers.edge(l) << layers.edge(l + 1);
    mix_fields(r, by_layer[static_cast<std::size_t>(l)]);
    out.rows["mixing_height"] += r.line();
  }
  for (int a = 0; a < o.annuli; ++a) {
    CsvRow r = frame_row(f);
    r << a << annuli.edge(a) << annuli.edge(a + 1);
    mix_fields(r, by_annulus[static_cast<std::size_t>(a)]);
    out.rows["mixing_radial"] += r.line();
  }
  for (std::size_t l = 0; l <= nl; ++l)
    for (std::size_t a = 0; a < na; ++a) {
      const std::size_t k = l * na + a;
      CsvRow r = frame_row(f);
      if (l == nl)
        r << "all" << layers.lo << layers.hi;
      else
        r << l << layers.edge(static_cast<int>(l)) << layers.edge(static_cast<int>(l) + 1);
      r << a << annuli.edge(static_cast<int>(a)) << annuli.edge(static_cast<int>(a) + 1)
        << n_small[k] << n_large[k] << conc(k) << conc(k) / m.P;
      out.rows["concentration"] += r.line();
    }
}

} // namespace

const std::vector<TableInfo>& frame_tables() {
  static const std::vector<TableInfo> t{
      {"coordination",
       "frame,step,time,species,n,mean_cn_particle,mean_cn_wall,mean_cn_total,cn_file_mismatch",
       "per species: mean contacts with particles and with walls (cn_file_mismatch: particles "
       "whose count differs from the run's own coordination column)"},
      {"cn_histogram",
       "frame,step,time,species,cn,n_by_particle_contacts,n_by_wall_contacts,n_by_total",
       "per species: how many particles have cn particle / wall / total contacts"},
      {"mixing_bed",
       "frame,step,time,n,n_sampled,n_excluded_moving,n_excluded_no_contact,psmi,psmi_poole,"
       "unlike,unlike_ratio,lacey,lacey_cell,lacey_cells_used,lacey_cells_dropped,segregation,"
       "c_centre_over_chi,c_wall_over_chi",
       "whole bed: particle-scale mixing index against the measured reference (psmi) and "
       "against Poole's random variance (psmi_poole), unlike-neighbour fraction and its ratio "
       "to the reference, Lacey index, segregation measure, c/chi of the inner and outer annulus"},
      {"mixing_height",
       "frame,step,time,layer,h_lo,h_hi,n_sampled,psmi,psmi_poole,unlike,unlike_ratio,few_samples",
       "mixing indices per height layer (few_samples = 1: fewer than 50 sampled particles, noisy)"},
      {"mixing_radial",
       "frame,step,time,annulus,xi_lo,xi_hi,n_sampled,psmi,psmi_poole,unlike,unlike_ratio,few_"
       "samples",
       "mixing indices per annulus of xi = r / R(h) (few_samples as in mixing_height)"},
      {"concentration",
       "frame,step,time,layer,h_lo,h_hi,annulus,xi_lo,xi_hi,n_small,n_large,c,c_over_chi",
       "small-particle volume concentration c = V_S / (V_S + V_L) per layer and annulus of "
       "resting particles (layer 'all': the whole bed), and c / chi"},
      {"velocity",
       "frame,step,time,species,n,n_moving,mean_speed,mean_v_radial,mean_v_vertical,max_speed",
       "per species: mean speed and mean radial (outward) and vertical (up) velocity"},
      {"velocity_field",
       "frame,step,time,species,r_lo,r_hi,h_lo,h_hi,n,mean_speed,mean_v_radial,mean_v_vertical",
       "per species: mean velocity in (r, h) bins with particles"},
  };
  return t;
}

const std::vector<TableInfo>& run_tables() {
  static const std::vector<TableInfo> t{
      {"final_particles",
       "id,species,x,y,z,h,r,xi,speed,cn_particle,cn_wall,resting,sampled,sample_c,unlike",
       "every particle of the final state: where it is, its contacts and its mixing sample"},
      {"trajectories", "id,species,frame,step,time,x,y,z,h,r,xi,speed",
       "the tracked particles at every frame they are in"},
      {"trajectory_summary",
       "id,species,first_time,stop_time,time_to_stop,path_length,final_h,final_r,final_xi",
       "per tracked particle: first seen, the time from which it stays at rest (speed <= "
       "v_still in every later frame; empty if it never does, or if it is at rest from its "
       "first frame on, i.e. stopped before it was first seen), path length over the frames, "
       "where it ends"},
  };
  return t;
}

AnalysisContext make_context(const Scene& scene, const AnalysisOptions& options) {
  AnalysisContext ctx{scene, HopperGeometry::of(scene), std::nullopt, "", {}, options};
  ctx.mixture = binary_mixture(scene, ctx.mixture_why);
  double d_ref = 0;
  for (const SpeciesSpec& s : scene.species) d_ref = std::max(d_ref, s.diameter);
  if (ctx.options.lacey_cell <= 0) ctx.options.lacey_cell = 2.5 * d_ref;
  if (ctx.options.field_bin <= 0) ctx.options.field_bin = 2 * d_ref;
  return ctx;
}

FrameResult analyse_frame(const Frame& f, const AnalysisContext& ctx) {
  FrameResult out;
  const ContactGraph g = find_contacts(f, ctx.scene.walls, ctx.options.gap);
  const Placement p = place(f, ctx.geometry);
  out.bed.n = static_cast<std::int64_t>(f.size());
  out.bed.n_beyond_wall = p.beyond;
  coordination_rows(f, g, static_cast<int>(f.species_names.size()), out);
  velocity_rows(f, p, ctx, out);
  if (ctx.mixture) mixing_rows(f, g, p, ctx, out);
  return out;
}

std::string final_particle_rows(const Frame& f, const AnalysisContext& ctx) {
  const ContactGraph g = find_contacts(f, ctx.scene.walls, ctx.options.gap);
  const Placement p = place(f, ctx.geometry);
  std::optional<BedSelection> bed;
  std::optional<ParticleSamples> smp;
  if (ctx.mixture) {
    bed = select_bed(f, g, ctx.options.v_still);
    smp = particle_samples(f, g, *ctx.mixture);
  }
  std::string rows;
  for (std::size_t i = 0; i < f.size(); ++i) {
    CsvRow r;
    r << f.id[i] << f.species_names[static_cast<std::size_t>(f.species[i])] << f.x[i].x()
      << f.x[i].y() << f.x[i].z() << p.h[i] << p.r[i] << p.xi[i] << f.v[i].norm()
      << g.particle_cn(i) << g.walls[i];
    if (bed)
      r << int(bed->resting[i]) << int(bed->sampled[i]) << smp->c[i] << smp->unlike[i];
    else
      r << int(f.v[i].norm() <= ctx.options.v_still) << "" << kNaN << kNaN;
    rows += r.line();
  }
  return rows;
}

MixingReference measure_reference(const Frame& ref, const Scene& ref_scene,
                                  const AnalysisContext& ctx) {
  if (!ctx.mixture)
    throw InputError("--reference '" + ref.source + "' given, but " + ctx.mixture_why);
  const BinaryMixture& m = *ctx.mixture;
  for (std::size_t s = 0; s < ctx.scene.species.size(); ++s) {
    const SpeciesSpec& want = ctx.scene.species[s];
    const bool found = s < ref_scene.species.size() && ref_scene.species[s].name == want.name &&
                       ref_scene.species[s].diameter == want.diameter &&
                       ref.species_names.size() > s && ref.species_names[s] == want.name;
    if (!found || ref_scene.species.size() != ctx.scene.species.size())
      throw InputError("--reference '" + ref.source + "': its species differ from the run's (" +
                       "expected species " + std::to_string(s) + " '" + want.name +
                       "' of diameter " + std::to_string(want.diameter) +
                       " m, in the same order): a reference must be a packing of the same mixture");
  }
  const ContactGraph g = find_contacts(ref, ref_scene.walls, ctx.options.gap);
  const BedSelection bed = select_bed(ref, g, ctx.options.v_still);
  // Its composition must be the run's mixture: S_ref^2 is measured about P = chi.
  double v_small = 0, v_all = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double v = sphere_volume(ref.radius[i]);
    v_all += v;
    if (ref.species[i] == m.small) v_small += v;
  }
  if (v_all <= 0 || std::abs(v_small / v_all - m.P) > 0.05)
    throw InputError("--reference '" + ref.source + "': its small-particle volume fraction is " +
                     std::to_string(v_all > 0 ? v_small / v_all : 0.0) + ", the run's chi is " +
                     std::to_string(m.P) +
                     " (more than 0.05 apart): a reference must be a packing of the same mixture");
  const ParticleSamples smp = particle_samples(ref, g, m);
  MixingSums sums;
  for (std::size_t i = 0; i < ref.size(); ++i)
    if (bed.sampled[i])
      sums.add(smp.c[i], sphere_volume(ref.radius[i]), smp.volume[i], smp.unlike[i], m.P);
  constexpr std::int64_t kMinSampled = 50;
  if (sums.n < kMinSampled)
    throw InputError("--reference '" + ref.source + "': only " + std::to_string(sums.n) +
                     " particles at rest with contacts (at least " + std::to_string(kMinSampled) +
                     " needed): is it a settled packing?");
  MixingReference r;
  r.measured = true;
  r.source = ref.source;
  r.n = sums.n;
  r.s2 = sums.s2();
  // Small samples of very unequal volumes have a large random variance (Poole's form gives about
  // 0.7 P(1 - P) for 2 and 5 mm spheres), so only a reference close to segregated is refused.
  if (r.s2 >= 0.9 * m.P * (1 - m.P))
    throw InputError(
        "--reference '" + ref.source + "' is not well mixed: its S^2 = " + std::to_string(r.s2) +
        " is within 10 % of the fully segregated P(1 - P) = " + std::to_string(m.P * (1 - m.P)));
  r.unlike = sums.unlike / static_cast<double>(sums.n);
  return r;
}

} // namespace segdem::analyze
