// Import of the authors' released SNGNN-2D (gnns4hri/sngnn2d, GPL-3.0) into this project's model
// file format, without torch. The checkpoint and parameter formats are described in the pack's
// FORMAT.md (../shared/data/authors_sngnn2d; scripts/fetch-authors-sngnn2d.sh fetches them):
//
// - SNGNN2D.tch is PyTorch's zip serialisation of a state_dict: a zip whose entries are stored
//   (never compressed), `<prefix>/data.pkl` a pickle (protocol 2) and `<prefix>/data/<key>` one raw
//   little-endian storage per tensor. The unpickler here accepts exactly the four globals such a
//   state_dict uses (collections.OrderedDict, torch._utils._rebuild_tensor_v2, torch.FloatStorage,
//   torch.LongStorage) and refuses any other: nothing is ever called or constructed.
// - SNGNN2D.prms is a pickle (protocol 4) of a dict of training parameters; its three globals
//   (numpy.core.multiarray.scalar, numpy.dtype, torch.nn.functional.relu) become inert values.
//
// The result is a model of graph schema 3 (paper), in the authors' order of relations (the
// checkpoint's first index of layers.l.weight is PaperRelation). Every problem is a ModelFileError
// naming the file, the entry and what was expected; corrupt input never reads out of bounds.
// Not engine material: the engine does not depend on this file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sngnn2d/model.hpp"

namespace sngnn2d::authors {

/// One tensor of the checkpoint, as float32 or int64 values, row-major.
struct CheckpointTensor {
  std::vector<std::uint32_t> dims;
  bool is_int64 = false;
  std::vector<float> f32;         ///< float32 tensors
  std::vector<std::int64_t> i64;  ///< int64 tensors
};

/// The state_dict in file order.
struct Checkpoint {
  std::vector<std::pair<std::string, CheckpointTensor>> entries;
  const CheckpointTensor* find(const std::string& name) const;
};

/// The parameters of SNGNN2D.prms the forward pass needs (FORMAT.md section 3).
struct Params {
  std::string net;  ///< "rgcn"
  int gnn_layers = 0;
  int cnn_layers = 0;
  int num_feats = 0;
  std::vector<int> num_hidden;
  int grid_width = 0;
  int image_width = 0;
  int num_rels = 0;
  double dev_loss = 0.0;  ///< stored in the model's metadata
};

/// @throws ModelFileError naming what is wrong (`what` names the source in messages).
Checkpoint parseCheckpoint(const std::vector<std::uint8_t>& bytes, const std::string& what);
Params parseParams(const std::vector<std::uint8_t>& bytes, const std::string& what);

/// The paper-schema model of a checkpoint and its parameters: widths from num_hidden, relation
/// matrices as bases with identity coefficients, loop_weight as the self weight, conv1 / conv3 as
/// the 5/2/1 (ReLU) and 3/2/1 (sigmoid) transposed convolutions, leaky ReLU between the graph
/// layers and a sigmoid after the last. @throws ModelFileError when shapes or counts differ from
/// what the parameters say.
Model modelFromAuthors(const Checkpoint& checkpoint, const Params& params);

/// Reads both files and converts. @throws ModelFileError.
Model importAuthors(const std::filesystem::path& checkpoint, const std::filesystem::path& params);

}  // namespace sngnn2d::authors
