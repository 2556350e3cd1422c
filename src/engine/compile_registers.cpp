// The neuron-per-lane tables of the AVX-512 single-rollout kernels, from the batched ones.
#include <algorithm>

#include "engine/program.hpp"

namespace ncp::engine {
namespace {

// The batched tables of one precision, by integrated neuron j and synapse k.
template <class T>
struct Sources {
  const std::vector<T>& self_weight;
  const std::vector<T>& leak;
  const std::vector<T>& den0;
  const std::vector<T>& a;
  const std::vector<T>& b;
  const std::vector<T>& w;
  const std::vector<T>& we;
  const std::vector<T>& gap_w;
};

template <class T, class Index>
void build(const CompiledData& d, const Sources<T>& from, int lanes, int max_neurons,
           RegisterTables<T, Index>& out) {
  const int m = static_cast<int>(d.integrated.size());
  out.fits = d.neurons <= max_neurons && m <= lanes;
  if (!out.fits) return;
  // Slots [0, fixed_slots) hold each lane's constant-source synapses, the rest its others.
  int fixed_slots = 0, varying_slots = 0, gap_slots = 0;
  for (int j = 0; j < m; ++j) {
    fixed_slots = std::max(fixed_slots, d.chem_vary[j] - d.chem_begin[j]);
    varying_slots = std::max(varying_slots, d.chem_begin[j + 1] - d.chem_vary[j]);
    gap_slots = std::max(gap_slots, d.gap_begin[j + 1] - d.gap_begin[j]);
  }
  const int chem_slots = fixed_slots + varying_slots;
  const auto width = static_cast<std::size_t>(lanes);
  const auto chem_size = static_cast<std::size_t>(chem_slots) * width;
  const auto gap_size = static_cast<std::size_t>(gap_slots) * width;
  out.self.assign(width, 0);
  out.self_weight.assign(width, T(0));
  out.leak.assign(width, T(0));
  out.den0.assign(width, T(1));  // unused lanes compute 0 / 1 and are never written back
  out.chem_index.assign(chem_size, 0);
  out.a.assign(chem_size, T(0));
  // Padding: a = 0 and b = -1000 give a denominator of exactly 1 (16 x is clamped, and 1 plus
  // the clamp's 2^x rounds to 1), w = 0: the sums stay unchanged bit for bit.
  out.b.assign(chem_size, T(-1000));
  out.w.assign(chem_size, T(0));
  out.we.assign(chem_size, T(0));
  out.gap_index.assign(gap_size, 0);
  out.gap_w.assign(gap_size, T(0));
  out.back.assign(static_cast<std::size_t>(max_neurons), 0);
  auto& r = out.program;
  r.back_mask = 0;
  r.lane_mask = 0;
  for (int j = 0; j < m; ++j) {
    const auto lane = static_cast<std::size_t>(j);
    out.self[lane] = static_cast<Index>(d.integrated[lane]);
    out.self_weight[lane] = from.self_weight[lane];
    out.leak[lane] = from.leak[lane];
    out.den0[lane] = from.den0[lane];
    for (int k = d.chem_begin[j]; k < d.chem_begin[j + 1]; ++k) {
      const int slot = k < d.chem_vary[j] ? k - d.chem_begin[j] : fixed_slots + k - d.chem_vary[j];
      const auto at = static_cast<std::size_t>(slot) * width + lane;
      const auto ks = static_cast<std::size_t>(k);
      out.chem_index[at] = static_cast<Index>(d.chem_src[ks]);
      out.a[at] = from.a[ks];
      out.b[at] = from.b[ks];
      out.w[at] = from.w[ks];
      out.we[at] = from.we[ks];
    }
    for (int k = d.gap_begin[j]; k < d.gap_begin[j + 1]; ++k) {
      const auto at = static_cast<std::size_t>(k - d.gap_begin[j]) * width + lane;
      out.gap_index[at] = static_cast<Index>(d.gap_other[static_cast<std::size_t>(k)]);
      out.gap_w[at] = from.gap_w[static_cast<std::size_t>(k)];
    }
    out.back[static_cast<std::size_t>(d.integrated[lane])] = static_cast<Index>(j);
    r.back_mask |= 1u << d.integrated[lane];
    r.lane_mask |= 1u << j;
  }
  r.unfolds = d.options.unfolds;
  r.fixed_slots = fixed_slots;
  r.chem_slots = chem_slots;
  r.gap_slots = gap_slots;
  r.self_index = out.self.data();
  r.self_weight = out.self_weight.data();
  r.leak = out.leak.data();
  r.den0 = out.den0.data();
  r.chem_index = out.chem_index.data();
  r.chem_a = out.a.data();
  r.chem_b = out.b.data();
  r.chem_w = out.w.data();
  r.chem_we = out.we.data();
  r.gap_index = out.gap_index.data();
  r.gap_w = out.gap_w.data();
  r.back_index = out.back.data();
}

}  // namespace

void compile_registers(CompiledData& d) {
  build(d,
        Sources<double>{d.cm_dt, d.leak, d.den0, d.chem_a, d.chem_b, d.chem_w, d.chem_we, d.gap_w},
        kRegisterLanes, kRegisterNeurons, d.registers);
  build(d, Sources<float>{d.f_lin, d.f_leak, d.f_den0, d.f_a, d.f_b, d.f_w, d.f_we, d.f_gap_w},
        kRegisterLanesF32, kRegisterNeuronsF32, d.registers_f32);
}

}  // namespace ncp::engine
