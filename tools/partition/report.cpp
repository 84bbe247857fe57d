#include "report.hpp"

#include "segdem/io/json.hpp"

#include <cmath>
#include <cstdio>

namespace segdem::partition_tool {

namespace {

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

// Twelve digits: the report's figures as before the JSON pieces were shared.
std::string json12(double x) {
  return json_number(x, 12);
}

std::string json_array(const std::vector<double>& v) {
  std::string o = "[";
  for (std::size_t k = 0; k < v.size(); ++k) o += (k ? ", " : "") + json12(v[k]);
  return o + "]";
}

} // namespace

void print_table(std::ostream& out, const Report& r) {
  const LoadedState& s = *r.state;
  const auto d = s.grid.dims();
  const Vec3 e = s.grid.cell_edge();
  out << "state " << s.state_path << " (step " << s.step << "), deck " << s.deck_source << "\n"
      << s.x.size() << " particles, " << r.counts->total_contacts << " touching pairs; grid "
      << d[0] << " x " << d[1] << " x " << d[2] << " cells of " << fmt("%.4g", e.x() * 1e3) << " x "
      << fmt("%.4g", e.y() * 1e3) << " x " << fmt("%.4g", e.z() * 1e3) << " mm\n"
      << "cost model (ns per step): " << fmt("%.3g", r.cost.work.cell_ns) << " per cell + "
      << fmt("%.3g", r.cost.work.particle_ns) << " per particle + "
      << fmt("%.3g", r.cost.work.contact_ns) << " per contact; " << fmt("%.3g", r.cost.ghost_ns)
      << " per ghost, " << fmt("%.3g", r.cost.message_ns) << " per neighbour rank\n"
      << "METIS: ubvec " << fmt("%.4g", r.ubvec) << ", seed " << r.metis.seed << ", ncuts "
      << r.metis.ncuts << "\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "%6s %-10s %9s %6s %9s %9s %6s %5s %9s %9s %7s %8s\n", "ranks",
                "method", "imbalance", "empty", "ghost/own", "ghost/max", "nbrs", "max", "edge cut",
                "split", "eff.", "time ms");
  out << line;
  for (const MapFigures& f : r.rows) {
    if (!f.ok) {
      std::snprintf(line, sizeof line, "%6d %-10s failed: ", f.ranks, f.method.c_str());
      out << line << f.note << "\n";
      continue;
    }
    std::snprintf(line, sizeof line,
                  "%6d %-10s %9.3f %6d %9.3f %9.3f %6.1f %5d %9lld %9lld %7.3f %8.1f\n", f.ranks,
                  f.method.c_str(), f.imbalance, f.empty_ranks, f.ghost_ratio, f.ghost_ratio_max,
                  f.neighbours_mean, f.neighbours_max, static_cast<long long>(f.edge_cut),
                  static_cast<long long>(f.split_contacts), f.efficiency, f.seconds * 1e3);
    out << line;
    if (!f.note.empty()) out << "       (" << f.method << ": " << f.note << ")\n";
  }
  out << "\nimbalance: max/mean work; ghost/own: ghosts per owned particle (all ranks, and the "
         "worst rank); nbrs: neighbour ranks (mean, max); split: touching pairs across ranks; "
         "eff.: predicted parallel efficiency\n";
}

void write_json(std::ostream& out, const Report& r) {
  const LoadedState& s = *r.state;
  const auto d = s.grid.dims();
  const Vec3 e = s.grid.cell_edge();
  out << "{\"state\": " << json_string(s.state_path) << ", \"deck\": " << json_string(s.deck_source)
      << ", \"step\": " << s.step << ", \"particles\": " << s.x.size()
      << ", \"contacts\": " << r.counts->total_contacts << ", \"grid\": {\"dims\": [" << d[0]
      << ", " << d[1] << ", " << d[2] << "], \"lo_m\": [" << json12(s.grid.lo().x()) << ", "
      << json12(s.grid.lo().y()) << ", " << json12(s.grid.lo().z()) << "], \"cell_edge_m\": ["
      << json12(e.x()) << ", " << json12(e.y()) << ", " << json12(e.z()) << "]}"
      << ", \"model\": {\"cell_ns\": " << json12(r.cost.work.cell_ns)
      << ", \"particle_ns\": " << json12(r.cost.work.particle_ns)
      << ", \"contact_ns\": " << json12(r.cost.work.contact_ns)
      << ", \"ghost_ns\": " << json12(r.cost.ghost_ns)
      << ", \"message_ns\": " << json12(r.cost.message_ns) << "}"
      << ", \"metis\": {\"ubvec\": " << json12(r.ubvec) << ", \"seed\": " << r.metis.seed
      << ", \"ncuts\": " << r.metis.ncuts << "}"
      << ", \"rows\": [";
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const MapFigures& f = r.rows[k];
    out << (k ? ",\n  " : "\n  ") << "{\"ranks\": " << f.ranks
        << ", \"method\": " << json_string(f.method) << ", \"ok\": " << (f.ok ? "true" : "false")
        << ", \"note\": " << json_string(f.note);
    if (f.ok)
      out << ", \"imbalance\": " << json12(f.imbalance)
          << ", \"particle_imbalance\": " << json12(f.particle_imbalance)
          << ", \"empty_ranks\": " << f.empty_ranks
          << ", \"ghost_ratio\": " << json12(f.ghost_ratio)
          << ", \"ghost_ratio_max\": " << json12(f.ghost_ratio_max)
          << ", \"ghosts_max\": " << f.ghosts_max
          << ", \"neighbours_mean\": " << json12(f.neighbours_mean)
          << ", \"neighbours_max\": " << f.neighbours_max << ", \"edge_cut\": " << f.edge_cut
          << ", \"split_contacts\": " << f.split_contacts
          << ", \"efficiency\": " << json12(f.efficiency) << ", \"seconds\": " << json12(f.seconds)
          << ", \"per_rank\": {\"work_ns\": " << json_array(f.work_ns)
          << ", \"owned\": " << json_array(f.owned) << ", \"ghosts\": " << json_array(f.ghosts)
          << ", \"neighbours\": " << json_array(f.neighbours)
          << ", \"split\": " << json_array(f.split) << ", \"step_ns\": " << json_array(f.step_ns)
          << "}";
    out << "}";
  }
  out << "\n]}\n";
}

} // namespace segdem::partition_tool
