// The pair pass over touching contacts, written once for any lane type T (contact/lanes.hpp):
// T = double evaluates one contact at a time (force_pass_scalar.cpp), T = Pack4 four at a time
// (force_pass_simd4.cpp, compiled for AVX2). The text is the same, so the IEEE operations and
// their order are the same, and both passes give bitwise the same forces. It reads raw arrays
// only, so the AVX2 unit instantiates nothing that the rest of the binary shares.
#pragma once

#include "segdem/contact/kinematics.hpp"
#include "segdem/contact/lanes.hpp"
#include "segdem/materials.hpp"

#include <cstddef>
#include <cstdint>

namespace segdem {

// What the pass reads and writes. Vectors are 3 consecutive doubles per particle / contact.
struct PairPassData {
  const double* x;
  const double* v;
  const double* omega;
  const double* radius;
  const int* contacts;
  const std::int32_t* a;
  const std::int32_t* b;
  const std::uint8_t* type;
  const std::int32_t* touching; // candidate index of each touching contact
  std::size_t first;            // the contacts [first, end) of `touching` are evaluated
  std::size_t end;
  const PairConstants* constants; // by pair type
  double dt;
  double* history;                // width H per slot
  const std::int32_t* history_at; // per candidate: its history slot
  const std::int32_t* result_at;  // per candidate: the index of its results
  double* force_a;                // results of candidate k at [stride * result_at[k], + 3)
  double* torque_a;
  double* torque_b;
  std::size_t stride;       // doubles from one contact's results to the next
  double max_overlap_ratio; // out: max delta / smaller diameter (not below its value on entry)
};

template <class T, class Law>
void evaluate_touching_pairs(const Law& law, PairPassData& d) {
  using L = LaneOps<T>;
  constexpr int W = L::kWidth;
  constexpr int H = Law::kHistory;
  T max_ratio = T(0.0);
  const std::size_t stride = d.stride;
  for (std::size_t t0 = d.first; t0 < d.end; t0 += W) {
    // A short last batch repeats its last contact in the spare lanes, which are not stored.
    const std::size_t used = d.end - t0 < W ? d.end - t0 : W;
    std::size_t t[W], ia[W], ib[W], at[W], hs[W];
    const PairConstants* c[W];
    T n_roll_values;
    for (int l = 0; l < W; ++l) {
      t[l] = t0 + (static_cast<std::size_t>(l) < used ? static_cast<std::size_t>(l) : used - 1);
      const auto k = static_cast<std::size_t>(d.touching[t[l]]);
      ia[l] = static_cast<std::size_t>(d.a[k]);
      ib[l] = static_cast<std::size_t>(d.b[k]);
      at[l] = stride * static_cast<std::size_t>(d.result_at[k]);
      hs[l] = static_cast<std::size_t>(H) * static_cast<std::size_t>(H > 0 ? d.history_at[k] : 0);
      c[l] = &d.constants[d.type[k]];
    }
    auto vec = [&](const double* base, const std::size_t* idx) {
      return Vec3T<T>{L::gather([&](int l) { return base[3 * idx[l]]; }),
                      L::gather([&](int l) { return base[3 * idx[l] + 1]; }),
                      L::gather([&](int l) { return base[3 * idx[l] + 2]; })};
    };
    auto per_pair = [&](double PairConstants::*field) {
      return L::gather([&](int l) { return c[l]->*field; });
    };
    const Vec3T<T> xa = vec(d.x, ia), xb = vec(d.x, ib);
    const T r_a = L::gather([&](int l) { return d.radius[ia[l]]; });
    const T r_b = L::gather([&](int l) { return d.radius[ib[l]]; });
    n_roll_values = L::gather([&](int l) {
      const int ca = d.contacts[ia[l]], cb = d.contacts[ib[l]];
      const int m = ca > cb ? ca : cb;
      return static_cast<double>(m > 1 ? m : 1);
    });

    const Vec3T<T> dv = xb - xa;
    const T dist = lane_sqrt(dot(dv, dv));
    ContactKinematicsT<T> k;
    k.n = (T(1.0) / dist) * dv; // one division, not three
    k.delta = (r_a + r_b) - dist;
    k.arm_i = r_a - T(0.5) * k.delta;
    k.arm_j = r_b - T(0.5) * k.delta;
    const Vec3T<T> wa = vec(d.omega, ia), wb = vec(d.omega, ib);
    k.u = (vec(d.v, ia) - vec(d.v, ib)) + cross(k.arm_i * wa + k.arm_j * wb, k.n);
    k.w_rel = wa - wb;
    k.n_roll = n_roll_values;

    PairConstantsT<T> pc;
    pc.r_eff = per_pair(&PairConstants::r_eff);
    pc.m_eff = per_pair(&PairConstants::m_eff);
    pc.e_eff = per_pair(&PairConstants::e_eff);
    pc.g_eff = per_pair(&PairConstants::g_eff);
    pc.hertz_k = per_pair(&PairConstants::hertz_k);
    pc.damp_n = per_pair(&PairConstants::damp_n);
    pc.mu = per_pair(&PairConstants::mu);
    pc.slip_ratio = per_pair(&PairConstants::slip_ratio);
    pc.damp_t = per_pair(&PairConstants::damp_t);
    pc.rolling_length = per_pair(&PairConstants::rolling_length);
    pc.i_eff = per_pair(&PairConstants::i_eff);

    T hist[H > 0 ? H : 1];
    for (int h = 0; h < H; ++h)
      hist[h] = L::gather([&](int l) { return d.history[hs[l] + static_cast<std::size_t>(h)]; });

    const ContactResultT<T> r = law.template evaluate<T>(pc, k, hist, d.dt);

    auto store = [&](double* base, const Vec3T<T>& v3) {
      L::scatter(v3.x, [&](int l, double v) {
        if (static_cast<std::size_t>(l) < used) base[at[l]] = v;
      });
      L::scatter(v3.y, [&](int l, double v) {
        if (static_cast<std::size_t>(l) < used) base[at[l] + 1] = v;
      });
      L::scatter(v3.z, [&](int l, double v) {
        if (static_cast<std::size_t>(l) < used) base[at[l] + 2] = v;
      });
    };
    store(d.force_a, r.force_i);
    store(d.torque_a, r.torque_i);
    store(d.torque_b, r.torque_j);
    for (int h = 0; h < H; ++h)
      L::scatter(hist[h], [&](int l, double v) {
        if (static_cast<std::size_t>(l) < used) d.history[hs[l] + static_cast<std::size_t>(h)] = v;
      });
    max_ratio = lane_max(max_ratio, k.delta / (T(2.0) * lane_min(r_a, r_b)));
  }
  const double m = L::max_lane(max_ratio);
  if (m > d.max_overlap_ratio) d.max_overlap_ratio = m;
}

} // namespace segdem
