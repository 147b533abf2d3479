// Random initialisation of a fresh model (the starting point of training, and tests' models).
#include <cmath>
#include <string>

#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d {

Model initRandomModel(const ArchitectureOptions& arch, std::uint64_t seed) {
  Model m;
  ModelHeader& h = m.header;
  h.kind = arch.kind;
  h.name = arch.kind == ModelKind::Score1D ? "sngnn1d" : "sngnn2d";
  h.version = "untrained-seed-" + std::to_string(seed);
  h.trained = false;
  h.seed = seed;
  h.num_relations = numRelations(arch.schema);
  h.num_bases = arch.num_bases;
  h.graph_schema = static_cast<int>(arch.schema);
  if (arch.schema == GraphSchema::Paper) {
    // The paper schema is the authors' graph, feature scales included (docs/conventions.md):
    // positions over 5 m (their v / 500 cm) and the raw human count, as import-authors writes.
    h.position_scale_m = 5.0;
    h.count_scale = 1.0;
  }
  h.gnn_widths.push_back(numFeatures(arch.schema));
  for (int w : arch.hidden_widths) h.gnn_widths.push_back(w);
  h.hidden_activation = arch.hidden_activation;
  if (arch.kind == ModelKind::Score1D) {
    h.gnn_widths.push_back(1);
    h.gnn_output_activation = Activation::Sigmoid;
    h.grid_n = 0;
    h.area_m = 0.0;
  } else {
    h.gnn_widths.push_back(arch.gnn_out_channels);
    h.gnn_output_activation = arch.gnn_output_activation;
    h.deconvs = {DeconvSpec{arch.deconv1_channels, 5, 2, 1, arch.hidden_activation},
                 DeconvSpec{1, 3, 2, 1, Activation::Sigmoid}};
  }
  h.metadata["note"] = "random initial weights; not trained";

  SplitMix64 rng{seed};
  // Uniform in [-bound, bound): the same weights for a seed on every machine.
  const auto uniform = [&rng](double bound) {
    return static_cast<float>((2.0 * rng.uniform01() - 1.0) * bound);
  };
  // Glorot-uniform basis and self weights. Each node sums a self term and a few relation means,
  // so the coefficients are scaled to keep the layer's output variance of order one.
  for (std::size_t l = 0; l + 1 < h.gnn_widths.size(); ++l) {
    const int in = h.gnn_widths[l], out = h.gnn_widths[l + 1];
    const double glorot = std::sqrt(6.0 / (in + out));
    const std::string p = "gnn." + std::to_string(l) + ".";
    const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
    Tensor basis{{u(h.num_bases), u(in), u(out)}, {}};
    basis.data.resize(static_cast<std::size_t>(h.num_bases) * in * out);
    for (float& v : basis.data) v = uniform(glorot);
    Tensor coeff{{u(h.num_relations), u(h.num_bases)}, {}};
    coeff.data.resize(static_cast<std::size_t>(h.num_relations) * h.num_bases);
    for (float& v : coeff.data) v = uniform(std::sqrt(3.0 / h.num_bases) * 0.5);
    Tensor self{{u(in), u(out)}, {}};
    self.data.resize(static_cast<std::size_t>(in) * out);
    for (float& v : self.data) v = uniform(glorot * 0.5);
    m.tensors[p + "basis"] = std::move(basis);
    m.tensors[p + "coeff"] = std::move(coeff);
    m.tensors[p + "self"] = std::move(self);
    m.tensors[p + "bias"] = Tensor{{u(out)}, std::vector<float>(out, 0.0f)};
  }
  int channels = h.gnn_widths.back();
  for (std::size_t d = 0; d < h.deconvs.size(); ++d) {
    const DeconvSpec& s = h.deconvs[d];
    const std::string p = "deconv." + std::to_string(d) + ".";
    // Each output pixel sums about Cin * (k / stride)^2 terms.
    const double fan = channels * (static_cast<double>(s.kernel) / s.stride) *
                       (static_cast<double>(s.kernel) / s.stride);
    Tensor w{{static_cast<std::uint32_t>(channels), static_cast<std::uint32_t>(s.out_channels),
              static_cast<std::uint32_t>(s.kernel), static_cast<std::uint32_t>(s.kernel)},
             {}};
    w.data.resize(static_cast<std::size_t>(channels) * s.out_channels * s.kernel * s.kernel);
    for (float& v : w.data) v = uniform(std::sqrt(3.0 / fan));
    m.tensors[p + "weight"] = std::move(w);
    m.tensors[p + "bias"] = Tensor{{static_cast<std::uint32_t>(s.out_channels)},
                                   std::vector<float>(s.out_channels, 0.0f)};
    channels = s.out_channels;
  }
  m.check();
  return m;
}

}  // namespace sngnn2d
