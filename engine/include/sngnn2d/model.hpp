// SNGNN model: architecture header plus float32 tensors, and the model file format.
//
// ## File format (versions 1 and 2), all integers little-endian
//
// Version 2 has the layout of version 1; it adds graph_schema 3 (paper), whose models have
// num_relations = 30 (PaperRelation, graph.hpp). saveModel writes the lowest version that holds
// the model (formatVersionFor): 1 for schemas 1 and 2, so their files stay byte for byte what they
// were and older engines still read them; 2 for schema 3, which an engine that reads only version
// 1 refuses on the version rather than on the schema.
//
//   offset  size  field
//   0       8     magic "SNGNNMDL"
//   8       4     uint32 format version (kModelFormatVersion)
//   12      4     uint32 header length H in bytes (at most kMaxModelHeaderBytes)
//   16      H     header: UTF-8 JSON object (the fields of ModelHeader, see toJson below)
//   16+H    4     uint32 tensor count T (at most kMaxModelTensors)
//   then T times:
//           4     uint32 name length L (at most 128)
//           L     name, ASCII
//           4     uint32 rank K (1..4)
//           4*K   uint32 dims
//           4*n   float32 data, n = product of dims, row-major (last dim fastest)
//   end-4   4     uint32 CRC-32 (IEEE, as zlib) of every byte before it
//
// Tensor names and shapes (in = widths[l], out = widths[l+1], R = num_relations, B = num_bases):
//   gnn.<l>.basis   [B, in, out]     basis matrices V_b
//   gnn.<l>.coeff   [R, B]           W_r = sum_b coeff[r, b] * V_b
//   gnn.<l>.self    [in, out]        self-connection W_0
//   gnn.<l>.bias    [out]
//   deconv.<d>.weight [Cin, Cout, k, k]   as PyTorch's ConvTranspose2d
//   deconv.<d>.bias   [Cout]
// Header key `graph_schema` (GraphSchema in graph.hpp): 1 static (21 node features), 2 dynamic
// (23: human velocities too), 3 paper (the authors' graph: 21 features, 30 relations); a header
// without it is schema 1. gnn_widths[0] must be the schema's feature count and num_relations its
// relation count (numRelations). The widths may change from layer to layer (the authors' network:
// 21 -> 25 -> 23 -> 22 -> 21 -> 20 -> 19 -> 18 -> 17). A model whose relation matrices are not
// shared through bases (the authors' checkpoint) is written with num_bases = num_relations,
// basis = the matrices W_r and coeff = the identity, which composes to W_r exactly.
// The loader checks the magic, version, lengths, CRC, that every tensor the header implies is
// present exactly once with its shape, and that nothing else is; it names what it expected and
// what it found.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sngnn2d/base/byte_io.hpp"  // crc32
#include "sngnn2d/graph.hpp"

namespace sngnn2d {

/// Newest format version this engine reads and writes.
inline constexpr std::uint32_t kModelFormatVersion = 2;
/// Oldest format version this engine reads.
inline constexpr std::uint32_t kMinModelFormatVersion = 1;
inline constexpr std::uint32_t kMaxModelHeaderBytes = 64u * 1024u;
inline constexpr std::uint32_t kMaxModelTensors = 256;
inline constexpr std::uint32_t kMaxTensorElements = 16u * 1024u * 1024u;
/// Widest layer (features or channels) a model may have.
inline constexpr int kMaxModelWidth = 4096;
/// Most R-GCN layers a model may have.
inline constexpr int kMaxModelLayers = 64;
/// Graph layout (node features, relation list) of a model whose header has no `graph_schema`:
/// the static schema (GraphSchema, graph.hpp, lists the others).
inline constexpr int kGraphSchemaVersion = static_cast<int>(GraphSchema::Static);

/// What a model computes. Written in the file's header as "2d" / "1d".
enum class ModelKind : std::uint8_t {
  Map2D,    ///< "2d": a map from the grid (SNGNN-2D)
  Score1D,  ///< "1d": one score at the room node (SNGNN-1D)
};
/// "2d" or "1d".
std::string toString(ModelKind kind);
/// @throws ConfigError for anything but "2d" and "1d".
ModelKind modelKindFromString(const std::string& name);

/// Activation functions a model may name.
enum class Activation { Identity, Elu, LeakyRelu, Relu, Sigmoid, Tanh };
std::string toString(Activation a);
/// @throws ConfigError for an unknown name.
Activation activationFromString(const std::string& name);

/// One transposed convolution (PyTorch ConvTranspose2d semantics, square kernel, no dilation).
struct DeconvSpec {
  int out_channels = 1;
  int kernel = 3;
  int stride = 2;
  int padding = 1;
  Activation activation = Activation::Sigmoid;  ///< applied to this layer's output
  friend bool operator==(const DeconvSpec&, const DeconvSpec&) = default;
};

/// What a model file says about itself. Everything the engine needs to run it.
struct ModelHeader {
  ModelKind kind = ModelKind::Map2D;  ///< a map from the grid, or one score at the room node
  std::string name = "sngnn2d";       ///< human-readable identity
  std::string version = "0";          ///< model version string (e.g. a date or training run id)
  bool trained = false;               ///< false for init-model output: never pretend it is trained
  std::uint64_t seed = 0;             ///< seed of the initialisation or training run
  int graph_schema = kGraphSchemaVersion;  ///< a GraphSchema value: 1 static, 2 dynamic, 3 paper
  int num_relations = 0;                   ///< must equal numRelations(graph_schema)
  int num_bases = 8;                       ///< basis matrices per R-GCN layer
  std::vector<int> gnn_widths;             ///< input features first, then each layer's output width
  Activation hidden_activation = Activation::Elu;      ///< between R-GCN layers
  Activation gnn_output_activation = Activation::Elu;  ///< after the last R-GCN layer
  int grid_n = 18;                                     ///< grid lattice side (2d only)
  double area_m = 8.0;              ///< side of the square the grid covers [m] (2d only)
  std::vector<DeconvSpec> deconvs;  ///< 2d only: applied to the C x N x N grid image
  double position_scale_m = 4.0;    ///< node positions are divided by this [m]
  double count_scale = 10.0;        ///< room node counts are divided by this
  std::map<std::string, std::string> metadata;  ///< free text: training data, metrics, ...
  friend bool operator==(const ModelHeader&, const ModelHeader&) = default;

  /// Side of the output image of a 2d model (grid_n through every deconvolution).
  int outputSize() const;
};

/// Row-major float tensor.
struct Tensor {
  std::vector<std::uint32_t> dims;
  std::vector<float> data;
  std::size_t size() const { return data.size(); }
};

/// A model: header plus named tensors.
struct Model {
  ModelHeader header;
  std::map<std::string, Tensor> tensors;

  /// The tensor names and shapes the header implies, in file order.
  static std::vector<std::pair<std::string, std::vector<std::uint32_t>>> expectedTensors(
      const ModelHeader& header);
  /// @throws ConfigError when the header is not self-consistent (widths, relations, deconvs,
  ///         output size) or tensors are missing, extra or of the wrong shape.
  void check() const;
  const Tensor& tensor(const std::string& name) const;
};

/// Architecture of a fresh model; defaults are the paper's 2D network (8 layers to C channels,
/// then 5/2/1 and 3/2/1 transposed convolutions: 18 -> 37 -> 73).
struct ArchitectureOptions {
  ModelKind kind = ModelKind::Map2D;
  GraphSchema schema = GraphSchema::Static;  ///< sets the input width: numFeatures(schema)
  std::vector<int> hidden_widths = {24, 24, 24, 24, 24, 24, 24};  ///< 7 hidden layers ...
  int gnn_out_channels = 8;                                       ///< ... then the 8th to C
  int num_bases = 8;
  int deconv1_channels = 8;
  Activation hidden_activation = Activation::Elu;
  Activation gnn_output_activation = Activation::Elu;
};

/// A model with seeded random weights (Glorot-uniform bases and self weights, zero biases),
/// header.trained = false. Used by tests and as the starting point of training. The architecture
/// is `arch`'s for every schema (the paper schema gets its 30 relations, not the authors' widths);
/// a paper-schema model gets the authors' feature scales (position_scale_m 5, count_scale 1).
/// @throws ConfigError for an unusable architecture.
Model initRandomModel(const ArchitectureOptions& arch, std::uint64_t seed);

/// The graph geometry a model was trained with: the 1D entity graph for a "1d" model, the grid
/// of grid_n x grid_n over area_m for a "2d" model, the feature scales and the graph schema of
/// the header.
/// Every GraphBuilder that feeds a model must be made from this.
GraphGeometry graphGeometryOf(const ModelHeader& header);

/// The format version saveModel writes for a header: 1, or 2 for graph_schema 3.
std::uint32_t formatVersionFor(const ModelHeader& header);

/// @throws ModelFileError naming what was expected and what was found.
Model loadModel(const std::filesystem::path& path);
/// Same, from bytes in memory (fuzzing, embedded models).
Model loadModelFromBytes(const std::vector<std::uint8_t>& bytes);
/// @throws ModelFileError on I/O failure; ConfigError when the model does not check().
void saveModel(const Model& model, const std::filesystem::path& path);
std::vector<std::uint8_t> saveModelToBytes(const Model& model);

}  // namespace sngnn2d
