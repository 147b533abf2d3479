// Gradient checks of the training kernels against central finite differences in double
// precision, per layer (every parameter tensor and the input, every entry, on small shapes) and
// for whole networks (real-size 2D and 1D models with narrow widths, a subset of every tensor's
// entries perturbed). Also: the training forward pass reproduces sngnn2d::Engine, and a network
// converts to and from sngnn2d::Model losslessly. The paper schema (graph schema 3, the authors'
// graph: 30 relations, typed self edges, summed parallel edges) gets the same checks on a graph
// with humans, objects, walls and interactions, where every relation the builder makes has edges.
//
// Error measure, per tensor: ||g - g_fd|| / max(||g||, ||g_fd||, 1e-8) over the checked entries.
// Each check prints its worst error ("[gradcheck] ...") so the margins are visible in the log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <random>
#include <string>

#include "matrix_compare.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/graph.hpp"
#include "sngnn2d/layers.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/training/backward.hpp"
#include "sngnn2d/training/fit.hpp"
#include "sngnn2d/training/network.hpp"

namespace sngnn2d::training {
namespace {

constexpr double kTolerance = 1e-4;  // the acceptance bound; measured errors are ~1e-9
constexpr double kStep = 1e-6;       // central-difference step (double)

Scene randomScene(std::mt19937& rng, int humans, int objects) {
  std::uniform_real_distribution<double> pos(-3.0, 3.0), ang(-M_PI, M_PI);
  Scene s;
  for (int k = 0; k < humans; ++k) s.humans.push_back({k + 1, pos(rng), pos(rng), ang(rng)});
  for (int k = 0; k < objects; ++k) s.objects.push_back({100 + k, pos(rng), pos(rng), ang(rng)});
  if (humans >= 2) s.interactions.push_back({1, 2});
  if (humans >= 3) s.interactions.push_back({3, 1});
  if (humans >= 1 && objects >= 1) s.interactions.push_back({1, 100});
  s.room = {{-3.5, -3.2}, {3.4, -3.2}, {3.4, 3.6}, {-3.5, 3.6}};
  return s;
}

std::vector<double> randomVector(std::mt19937& rng, std::size_t n, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

double norm(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double relativeError(const std::vector<double>& g, const std::vector<double>& fd) {
  std::vector<double> d(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) d[i] = g[i] - fd[i];
  return norm(d) / std::max({norm(g), norm(fd), 1e-8});
}

// Central differences of `loss` w.r.t. each of `values` (perturbed in place and restored).
template <typename F>
std::vector<double> finiteDifferences(std::vector<double>& values, F&& loss) {
  std::vector<double> fd(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    values[i] = v + kStep;
    const double up = loss();
    values[i] = v - kStep;
    const double down = loss();
    values[i] = v;
    fd[i] = (up - down) / (2.0 * kStep);
  }
  return fd;
}

::testing::AssertionResult gradientClose(const std::string& what, const std::vector<double>& g,
                                         const std::vector<double>& fd) {
  const double e = relativeError(g, fd);
  std::printf("[gradcheck] %-40s rel. error %.2e (norm %.3e, %zu entries)\n", what.c_str(), e,
              norm(g), g.size());
  if (e < kTolerance && norm(fd) > 0.0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << ": relative error " << e << ", |g| = " << norm(g) << ", |g_fd| = " << norm(fd);
}

// A graph with a 5 x 5 grid in which every relation has edges.
Graph smallGridGraph() {
  std::mt19937 rng(7);
  GraphGeometry geo;
  geo.grid_n = 5;
  const Graph g = GraphBuilder(geo).build(randomScene(rng, 4, 2));
  for (const auto& rel : g.relations) EXPECT_GT(rel.numEdges(), 0u);
  return g;
}

// The paper schema (graph schema 3): the authors' feature scales, as initRandomModel gives a
// paper model.
GraphGeometry paperGeometry(int grid_n) {
  GraphGeometry geo;
  geo.schema = GraphSchema::Paper;
  geo.grid_n = grid_n;
  geo.position_scale_m = 5.0;
  geo.count_scale = 1.0;
  return geo;
}

// Humans, objects, walls (the room of randomScene: 2 pieces per edge), a human-human pair listed
// twice (parallel edges, summed) and a human-object interaction.
Scene paperScene(std::mt19937& rng) {
  Scene s = randomScene(rng, 4, 2);
  s.interactions.push_back({2, 1});
  return s;
}

// Every paper relation the builder makes has edges (all but g_l and l_g, which no graph has).
void expectEveryPaperRelation(const Graph& g) {
  ASSERT_EQ(g.schema, GraphSchema::Paper);
  ASSERT_EQ(g.relations.size(), static_cast<std::size_t>(kNumRelationsPaper));
  EXPECT_GT(g.num_walls, 0);
  for (int r = 0; r < kNumRelationsPaper; ++r) {
    const bool never = r == static_cast<int>(PaperRelation::GridToRoom) ||
                       r == static_cast<int>(PaperRelation::RoomToGrid);
    EXPECT_EQ(g.relations[r].numEdges() > 0, !never) << paperRelationName(r);
  }
  // The pair listed twice: two parallel edges into one destination.
  const RelationEdges& pp = g.relations[static_cast<int>(PaperRelation::HumanToHuman)];
  EXPECT_GT(pp.numEdges(), pp.dst.size());
}

// A paper graph on a 5 x 5 grid.
Graph smallPaperGraph() {
  std::mt19937 rng(17);
  const Graph g = GraphBuilder(paperGeometry(5)).build(paperScene(rng));
  expectEveryPaperRelation(g);
  return g;
}

const Activation kAllActivations[] = {Activation::Identity,  Activation::Elu,
                                      Activation::LeakyRelu, Activation::Relu,
                                      Activation::Sigmoid,   Activation::Tanh};

// ---- Activations ----------------------------------------------------------------------------

TEST(ActivationBackward, MatchesFiniteDifferences) {
  std::mt19937 rng(1);
  for (Activation act : kAllActivations) {
    std::vector<double> z = randomVector(rng, 200, 3.0);
    for (double& v : z)
      if (std::abs(v) < 1e-3) v = 0.5;  // keep away from the kinks
    const std::vector<double> r = randomVector(rng, z.size());
    const auto loss = [&] {
      std::vector<double> y = z;
      forwardActivation(act, y.data(), y.size());
      double s = 0.0;
      for (std::size_t i = 0; i < y.size(); ++i) s += r[i] * y[i];
      return s;
    };
    std::vector<double> y = z;
    forwardActivation(act, y.data(), y.size());
    std::vector<double> g = r;
    backwardActivation(act, y.data(), g.data(), g.size());
    EXPECT_TRUE(gradientClose("activation " + toString(act), g, finiteDifferences(z, loss)));
  }
}

TEST(ActivationForward, MatchesEngineToFloatRounding) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  for (Activation act : kAllActivations) {
    std::vector<float> a(500);
    for (float& v : a) v = u(rng);
    std::vector<float> b = a;
    applyActivation(act, a.data(), a.size());
    forwardActivation(act, b.data(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_NEAR(a[i], b[i], 2e-7 * std::max(1.0f, std::abs(a[i]))) << toString(act) << " " << i;
    }
  }
}

// ---- R-GCN ----------------------------------------------------------------------------------

struct RgcnCase {
  int in = 4, out = 3, bases = 3;
  int relations = kNumRelations;  // the graph's schema's: numRelations(g.schema)
  std::vector<double> basis, coeff, self, bias, h, r;
};

RgcnCase randomRgcnCase(std::mt19937& rng, int nodes, int relations = kNumRelations) {
  RgcnCase c;
  c.relations = relations;
  c.basis = randomVector(rng, static_cast<std::size_t>(c.bases) * c.in * c.out);
  c.coeff = randomVector(rng, static_cast<std::size_t>(c.relations) * c.bases);
  c.self = randomVector(rng, static_cast<std::size_t>(c.in) * c.out);
  c.bias = randomVector(rng, static_cast<std::size_t>(c.out));
  c.h = randomVector(rng, static_cast<std::size_t>(nodes) * c.in);
  c.r = randomVector(rng, static_cast<std::size_t>(nodes) * c.out);
  return c;
}

// L = sum(r .* layer(h)).
double rgcnLoss(const Graph& g, const RgcnCase& c, Activation act, LatticePath path) {
  RgcnWeights<double> w;
  w.compose(c.in, c.out, c.relations, c.bases, c.basis.data(), c.coeff.data(), c.self.data(),
            c.bias.data(), act);
  Matrix<double> y(g.num_nodes, c.out);
  RgcnScratch<double> s;
  forwardRgcn<double>(g, w, ConstMatrixMap<double>(c.h.data(), g.num_nodes, c.in),
                      MatrixMap<double>(y.data(), y.rows(), y.cols()), s, path);
  double l = 0.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) l += c.r[static_cast<std::size_t>(i)] * y.data()[i];
  return l;
}

struct RgcnGrad {
  std::vector<double> basis, coeff, self, bias, h;
};

RgcnGrad rgcnGradient(const Graph& g, const RgcnCase& c, Activation act, LatticePath path) {
  RgcnWeights<double> w;
  w.compose(c.in, c.out, c.relations, c.bases, c.basis.data(), c.coeff.data(), c.self.data(),
            c.bias.data(), act);
  Matrix<double> y(g.num_nodes, c.out);
  RgcnScratch<double> s;
  const ConstMatrixMap<double> h(c.h.data(), g.num_nodes, c.in);
  forwardRgcn<double>(g, w, h, MatrixMap<double>(y.data(), y.rows(), y.cols()), s, path);
  std::vector<double> d_y = c.r;
  std::vector<double> d_rel(static_cast<std::size_t>(c.relations) * c.in * c.out, 0.0);
  RgcnGrad out;
  out.self.assign(c.self.size(), 0.0);
  out.bias.assign(c.bias.size(), 0.0);
  out.h.assign(c.h.size(), 0.0);
  out.basis.assign(c.basis.size(), 0.0);
  out.coeff.assign(c.coeff.size(), 0.0);
  backwardRgcn<double>(g, w, h, ConstMatrixMap<double>(y.data(), y.rows(), y.cols()),
                       MatrixMap<double>(d_y.data(), g.num_nodes, c.out), out.h.data(),
                       {d_rel.data(), out.self.data(), out.bias.data()}, s, path);
  backwardBasis(c.relations, c.bases, c.in, c.out, c.basis.data(), c.coeff.data(), d_rel.data(),
                out.basis.data(), out.coeff.data());
  return out;
}

void checkRgcn(LatticePath path, const char* path_name) {
  const Graph g = smallGridGraph();
  std::mt19937 rng(3);
  for (Activation act : kAllActivations) {
    RgcnCase c = randomRgcnCase(rng, g.num_nodes);
    const RgcnGrad grad = rgcnGradient(g, c, act, path);
    const auto loss = [&] { return rgcnLoss(g, c, act, path); };
    const std::string p = std::string("rgcn/") + path_name + "/" + toString(act) + " ";
    EXPECT_TRUE(gradientClose(p + "basis", grad.basis, finiteDifferences(c.basis, loss)));
    EXPECT_TRUE(gradientClose(p + "coeff", grad.coeff, finiteDifferences(c.coeff, loss)));
    EXPECT_TRUE(gradientClose(p + "self", grad.self, finiteDifferences(c.self, loss)));
    EXPECT_TRUE(gradientClose(p + "bias", grad.bias, finiteDifferences(c.bias, loss)));
    EXPECT_TRUE(gradientClose(p + "input", grad.h, finiteDifferences(c.h, loss)));
  }
}

TEST(RgcnBackward, MatchesFiniteDifferencesOnLatticePath) {
  checkRgcn(LatticePath::Im2col, "im2col");
}

TEST(RgcnBackward, MatchesFiniteDifferencesOnEdgePath) {
  checkRgcn(LatticePath::Edges, "edges");
}

TEST(RgcnBackward, MatchesFiniteDifferencesWithoutGrid) {
  std::mt19937 rng(4);
  GraphGeometry geo;
  geo.with_grid = false;
  const Graph g = GraphBuilder(geo).build(randomScene(rng, 5, 3));
  RgcnCase c = randomRgcnCase(rng, g.num_nodes);
  const RgcnGrad grad = rgcnGradient(g, c, Activation::Elu, LatticePath::Im2col);
  const auto loss = [&] { return rgcnLoss(g, c, Activation::Elu, LatticePath::Im2col); };
  EXPECT_TRUE(gradientClose("rgcn/1d basis", grad.basis, finiteDifferences(c.basis, loss)));
  EXPECT_TRUE(gradientClose("rgcn/1d coeff", grad.coeff, finiteDifferences(c.coeff, loss)));
  EXPECT_TRUE(gradientClose("rgcn/1d self", grad.self, finiteDifferences(c.self, loss)));
  EXPECT_TRUE(gradientClose("rgcn/1d input", grad.h, finiteDifferences(c.h, loss)));
}

TEST(RgcnBackward, LatticeAndEdgePathsAgree) {
  const Graph g = smallGridGraph();
  std::mt19937 rng(5);
  const RgcnCase c = randomRgcnCase(rng, g.num_nodes);
  EXPECT_NEAR(rgcnLoss(g, c, Activation::Elu, LatticePath::Im2col),
              rgcnLoss(g, c, Activation::Elu, LatticePath::Edges), 1e-12);
  const RgcnGrad a = rgcnGradient(g, c, Activation::Elu, LatticePath::Im2col);
  const RgcnGrad b = rgcnGradient(g, c, Activation::Elu, LatticePath::Edges);
  EXPECT_LT(relativeError(a.basis, b.basis), 1e-12);
  EXPECT_LT(relativeError(a.coeff, b.coeff), 1e-12);
  EXPECT_LT(relativeError(a.self, b.self), 1e-12);
  EXPECT_LT(relativeError(a.h, b.h), 1e-12);
}

// The trainer's first R-GCN layer of model `m` (its biases randomised, so that they count) on
// graph `g`, along each of `paths`, against the engine's kernel.
void expectFirstLayerMatchesEngine(const Graph& g, Model m, std::mt19937& rng,
                                   std::initializer_list<LatticePath> paths) {
  for (auto& [name, t] : m.tensors)
    for (float& v : t.data)
      if (name.find("bias") != std::string::npos)
        v = std::uniform_real_distribution<float>(-1, 1)(rng);
  const RgcnLayer engine_layer = RgcnLayer::fromModel(m, 0, Activation::Elu);
  Network<float> net(m);
  RowMatrixXf expected(g.num_nodes, engine_layer.out);
  std::vector<float> scratch;
  rgcnForward(g, engine_layer, g.featureMatrix(),
              RowMap(expected.data(), expected.rows(), expected.cols()), scratch);
  for (LatticePath path : paths) {
    Matrix<float> y(g.num_nodes, engine_layer.out);
    RgcnScratch<float> s;
    forwardRgcn<float>(g, net.rgcnWeights(0), g.featureMatrix(),
                       MatrixMap<float>(y.data(), y.rows(), y.cols()), s, path);
    EXPECT_TRUE(test::matricesNear(y, expected, 1e-5));
  }
}

TEST(RgcnForward, MatchesEngineKernel) {
  std::mt19937 rng(6);
  GraphGeometry geo;
  const Graph g = GraphBuilder(geo).build(randomScene(rng, 6, 3));
  ArchitectureOptions arch;
  expectFirstLayerMatchesEngine(g, initRandomModel(arch, 9), rng,
                                {LatticePath::Im2col, LatticePath::Edges});
}

// The paper schema's 30 relations never take the im2col lattice (which is the 24-relation
// lattice): both path choices run every relation through its edges, typed self edges and
// parallel edges included.
TEST(RgcnBackward, MatchesFiniteDifferencesOnPaperGraph) {
  const Graph g = smallPaperGraph();
  std::mt19937 rng(18);
  for (Activation act : kAllActivations) {
    RgcnCase c = randomRgcnCase(rng, g.num_nodes, kNumRelationsPaper);
    RgcnWeights<double> w;
    w.compose(c.in, c.out, c.relations, c.bases, c.basis.data(), c.coeff.data(), c.self.data(),
              c.bias.data(), act);
    EXPECT_FALSE(usesLattice(g, w, LatticePath::Im2col));
    const RgcnGrad grad = rgcnGradient(g, c, act, LatticePath::Im2col);
    const RgcnGrad edges = rgcnGradient(g, c, act, LatticePath::Edges);
    EXPECT_EQ(grad.coeff, edges.coeff);
    const auto loss = [&] { return rgcnLoss(g, c, act, LatticePath::Im2col); };
    const std::string p = std::string("rgcn/paper/") + toString(act) + " ";
    EXPECT_TRUE(gradientClose(p + "basis", grad.basis, finiteDifferences(c.basis, loss)));
    EXPECT_TRUE(gradientClose(p + "coeff", grad.coeff, finiteDifferences(c.coeff, loss)));
    EXPECT_TRUE(gradientClose(p + "self", grad.self, finiteDifferences(c.self, loss)));
    EXPECT_TRUE(gradientClose(p + "bias", grad.bias, finiteDifferences(c.bias, loss)));
    EXPECT_TRUE(gradientClose(p + "input", grad.h, finiteDifferences(c.h, loss)));
  }
}

TEST(RgcnForward, MatchesEngineKernelOnPaperGraph) {
  std::mt19937 rng(19);
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Paper;
  Model m = initRandomModel(arch, 20);
  const Graph g = GraphBuilder(graphGeometryOf(m.header)).build(paperScene(rng));
  expectEveryPaperRelation(g);
  expectFirstLayerMatchesEngine(g, std::move(m), rng, {LatticePath::Im2col});
}

// ---- Transposed convolution -----------------------------------------------------------------

TEST(DeconvBackward, MatchesFiniteDifferences) {
  std::mt19937 rng(8);
  struct Shape {
    int size, cin, cout, kernel, stride, padding;
    Activation act;
  };
  const Shape shapes[] = {{4, 3, 2, 5, 2, 1, Activation::Elu},
                          {4, 2, 1, 3, 2, 1, Activation::Sigmoid},
                          {3, 2, 3, 3, 1, 0, Activation::Identity},
                          {5, 2, 2, 4, 3, 2, Activation::Tanh}};
  for (const Shape& sh : shapes) {
    const DeconvSpec spec{sh.cout, sh.kernel, sh.stride, sh.padding, sh.act};
    std::vector<double> wt =
        randomVector(rng, static_cast<std::size_t>(sh.cin) * sh.cout * sh.kernel * sh.kernel);
    std::vector<double> bias = randomVector(rng, static_cast<std::size_t>(sh.cout));
    std::vector<double> in =
        randomVector(rng, static_cast<std::size_t>(sh.size) * sh.size * sh.cin);
    DeconvWeights<double> w;
    w.pack(sh.cin, spec, wt.data(), bias.data());
    const int osize = w.outputSize(sh.size);
    const std::size_t out_n = static_cast<std::size_t>(osize) * osize * sh.cout;
    const std::vector<double> r = randomVector(rng, out_n);
    const auto loss = [&] {
      DeconvWeights<double> lw;
      lw.pack(sh.cin, spec, wt.data(), bias.data());
      Matrix<double> y(static_cast<Eigen::Index>(osize) * osize, sh.cout);
      DeconvScratch<double> cols;
      forwardDeconv<double>(lw, sh.size,
                            ConstMatrixMap<double>(in.data(), sh.size * sh.size, sh.cin),
                            MatrixMap<double>(y.data(), y.rows(), y.cols()), cols);
      double l = 0.0;
      for (std::size_t i = 0; i < out_n; ++i) l += r[i] * y.data()[i];
      return l;
    };
    Matrix<double> y(static_cast<Eigen::Index>(osize) * osize, sh.cout);
    DeconvScratch<double> cols;
    const ConstMatrixMap<double> in_map(in.data(), sh.size * sh.size, sh.cin);
    forwardDeconv<double>(w, sh.size, in_map, MatrixMap<double>(y.data(), y.rows(), y.cols()),
                          cols);
    std::vector<double> d_y = r;
    std::vector<double> d_packed(static_cast<std::size_t>(w.weight.size()), 0.0);
    std::vector<double> d_w(wt.size(), 0.0), d_b(bias.size(), 0.0), d_in(in.size(), 0.0);
    backwardDeconv<double>(w, sh.size, in_map, ConstMatrixMap<double>(y.data(), y.rows(), y.cols()),
                           MatrixMap<double>(d_y.data(), y.rows(), y.cols()), d_in.data(),
                           d_packed.data(), d_b.data(), cols);
    w.unpackGradient(d_packed.data(), d_w.data());
    const std::string p = "deconv k" + std::to_string(sh.kernel) + "s" + std::to_string(sh.stride) +
                          "p" + std::to_string(sh.padding) + " " + toString(sh.act) + " ";
    EXPECT_TRUE(gradientClose(p + "weight", d_w, finiteDifferences(wt, loss)));
    EXPECT_TRUE(gradientClose(p + "bias", d_b, finiteDifferences(bias, loss)));
    EXPECT_TRUE(gradientClose(p + "input", d_in, finiteDifferences(in, loss)));
  }
}

TEST(DeconvForward, MatchesEngineKernel) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<float> u(-1, 1);
  Model m = initRandomModel(ArchitectureOptions{}, 12);
  for (float& v : m.tensors["deconv.0.bias"].data) v = u(rng);
  Network<float> net(m);
  const DeconvLayer engine_layer = DeconvLayer::fromModel(m, 0);
  RowMatrixXf in(18 * 18, engine_layer.in_channels);
  for (Eigen::Index i = 0; i < in.size(); ++i) in.data()[i] = u(rng);
  const int osize = engine_layer.outputSize(18);
  RowMatrixXf expected(osize * osize, engine_layer.out_channels), got = expected;
  std::vector<float> cols;
  deconvForward(engine_layer, 18, ConstRowMap(in.data(), in.rows(), in.cols()),
                RowMap(expected.data(), expected.rows(), expected.cols()), cols);
  DeconvScratch<float> tcols;
  forwardDeconv<float>(net.deconvWeights(0), 18,
                       ConstMatrixMap<float>(in.data(), in.rows(), in.cols()),
                       MatrixMap<float>(got.data(), got.rows(), got.cols()), tcols);
  EXPECT_TRUE(test::matricesNear(got, expected, 1e-6));  // same gemm; ELU exp vectorised
}

// ---- Loss -----------------------------------------------------------------------------------

TEST(MseLoss, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::vector<double> y = randomVector(rng, 50);
  std::vector<float> t(50);
  for (float& v : t) v = std::uniform_real_distribution<float>(0, 1)(rng);
  std::vector<double> g(50);
  const double l = mseLoss<double>(y.data(), t.data(), y.size(), g.data());
  double expected = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) expected += (y[i] - t[i]) * (y[i] - t[i]) / 50.0;
  EXPECT_NEAR(l, expected, 1e-14);
  const auto loss = [&] { return mseLoss<double>(y.data(), t.data(), y.size(), nullptr); };
  EXPECT_TRUE(gradientClose("mse", g, finiteDifferences(y, loss)));
}

// ---- Whole networks -------------------------------------------------------------------------

// A real-size model (8 R-GCN layers, 2d: 18 -> 37 -> 73) with narrow widths and 2 bases, random
// biases so that every tensor matters.
Model narrowModel(ModelKind kind, Activation hidden, std::uint64_t seed,
                  GraphSchema schema = GraphSchema::Static) {
  ArchitectureOptions arch;
  arch.kind = kind;
  arch.schema = schema;
  arch.hidden_widths = {4, 3, 4, 3, 4, 3, 4};
  arch.gnn_out_channels = 3;
  arch.num_bases = 2;
  arch.deconv1_channels = 3;
  arch.hidden_activation = hidden;
  Model m = initRandomModel(arch, seed);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  for (auto& [name, t] : m.tensors)
    if (name.find("bias") != std::string::npos)
      for (float& v : t.data) v = u(rng);
  return m;
}

// Checks up to `per_tensor` entries of every tensor (all of the small ones), chosen at random.
void checkNetworkGradient(const Model& m, const Sample& sample, std::size_t per_tensor,
                          const std::string& label) {
  Network<double> net(m);
  Workspace<double> ws;
  std::vector<double> expanded(net.layout().numExpanded(), 0.0);
  net.lossAndGradient(sample, ws, expanded.data());
  std::vector<double> grad(net.numParameters());
  net.projectGradient(expanded.data(), grad.data());
  std::mt19937 rng(99);
  for (const TensorSlot& slot : net.layout().tensors()) {
    std::vector<std::size_t> idx(slot.size);
    for (std::size_t k = 0; k < slot.size; ++k) idx[k] = slot.offset + k;
    std::shuffle(idx.begin(), idx.end(), rng);
    if (idx.size() > per_tensor) idx.resize(per_tensor);
    std::vector<double> g, fd;
    for (std::size_t i : idx) {
      double& p = net.parameters()[i];
      const double v = p;
      p = v + kStep;
      net.refresh();
      const double up = net.loss(sample, ws);
      p = v - kStep;
      net.refresh();
      const double down = net.loss(sample, ws);
      p = v;
      net.refresh();
      g.push_back(grad[i]);
      fd.push_back((up - down) / (2.0 * kStep));
    }
    EXPECT_TRUE(gradientClose(label + " " + slot.name, g, fd));
  }
}

TEST(NetworkGradient, MatchesFiniteDifferences2d) {
  const Model m = narrowModel(ModelKind::Map2D, Activation::Elu, 21);
  std::mt19937 rng(22);
  const Graph g = GraphBuilder(GraphGeometry{}).build(randomScene(rng, 5, 3));
  std::vector<float> target(kMapCells);
  for (float& v : target) v = std::uniform_real_distribution<float>(0, 1)(rng);
  checkNetworkGradient(m, Sample{&g, target.data(), 0.0f}, 10, "net2d");
}

TEST(NetworkGradient, MatchesFiniteDifferences1d) {
  const Model m = narrowModel(ModelKind::Score1D, Activation::Tanh, 23);
  std::mt19937 rng(24);
  GraphGeometry geo;
  geo.with_grid = false;
  const Graph g = GraphBuilder(geo).build(randomScene(rng, 5, 3));
  checkNetworkGradient(m, Sample{&g, nullptr, 0.9f}, 12, "net1d");
}

// The paper schema (schema 3): a real-size 2d model (18 x 18 grid, 8 layers, the two transposed
// convolutions) and a 1d one, on paper graphs with every relation the builder makes.
TEST(NetworkGradient, MatchesFiniteDifferences2dPaper) {
  const Model m = narrowModel(ModelKind::Map2D, Activation::Elu, 27, GraphSchema::Paper);
  ASSERT_EQ(m.header.num_relations, kNumRelationsPaper);
  std::mt19937 rng(28);
  const Graph g = GraphBuilder(graphGeometryOf(m.header)).build(paperScene(rng));
  expectEveryPaperRelation(g);
  std::vector<float> target(kMapCells);
  for (float& v : target) v = std::uniform_real_distribution<float>(0, 1)(rng);
  checkNetworkGradient(m, Sample{&g, target.data(), 0.0f}, 10, "net2d/paper");
}

TEST(NetworkGradient, MatchesFiniteDifferences1dPaper) {
  const Model m = narrowModel(ModelKind::Score1D, Activation::Elu, 29, GraphSchema::Paper);
  std::mt19937 rng(30);
  const Graph g = GraphBuilder(graphGeometryOf(m.header)).build(paperScene(rng));
  EXPECT_EQ(g.grid_n, 0);
  checkNetworkGradient(m, Sample{&g, nullptr, 0.7f}, 12, "net1d/paper");
}

// The float training path gives the double path's gradient to float accuracy, and the lattice
// paths agree.
TEST(NetworkGradient, FloatMatchesDoubleAndPathsAgree) {
  const Model m = narrowModel(ModelKind::Map2D, Activation::Elu, 25);
  std::mt19937 rng(26);
  const Graph g = GraphBuilder(GraphGeometry{}).build(randomScene(rng, 4, 2));
  std::vector<float> target(kMapCells);
  for (float& v : target) v = std::uniform_real_distribution<float>(0, 1)(rng);
  const Sample sample{&g, target.data(), 0.0f};
  const auto gradientOf = [&](auto scalar, LatticePath path) {
    using T = decltype(scalar);
    Network<T> net(m);
    net.setLatticePath(path);
    Workspace<T> ws;
    std::vector<T> expanded(net.layout().numExpanded(), T(0));
    net.lossAndGradient(sample, ws, expanded.data());
    std::vector<T> grad(net.numParameters());
    net.projectGradient(expanded.data(), grad.data());
    return std::vector<double>(grad.begin(), grad.end());
  };
  const auto reference = gradientOf(0.0, LatticePath::Im2col);
  EXPECT_LT(relativeError(gradientOf(0.0, LatticePath::Edges), reference), 1e-12);
  const double float_error = relativeError(gradientOf(0.0f, LatticePath::Im2col), reference);
  std::printf("[gradcheck] float vs double gradient: rel. error %.2e\n", float_error);
  EXPECT_LT(float_error, 1e-4);
}

// ---- Forward equals the engine; model round trip --------------------------------------------

Model withRandomBiases(Model m, std::uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  for (auto& [name, t] : m.tensors)
    if (name.find("bias") != std::string::npos)
      for (float& v : t.data) v = u(rng);
  return m;
}

TEST(NetworkForward, MatchesEngine2d) {
  const Model m = withRandomBiases(initRandomModel(ArchitectureOptions{}, 31), 32);
  const Engine engine(m);
  std::mt19937 rng(33);
  for (int k = 0; k < 3; ++k) {
    const Graph g = engine.graphBuilder().build(randomScene(rng, 2 + 2 * k, 1 + k));
    MapF expected;
    engine.forward(g, expected);
    for (LatticePath path : {LatticePath::Im2col, LatticePath::Edges}) {
      Network<float> net(m);
      net.setLatticePath(path);
      Workspace<float> ws;
      net.forward(g, ws);
      ASSERT_EQ(ws.map().size(), kMapCells);
      const Eigen::Map<const MapF> got(ws.map().data(), kMapSize, kMapSize);
      EXPECT_TRUE(test::matricesNear(got, expected, 1e-5)) << "scene " << k;
      std::printf("[forward] 2d scene %d (%s): max |net - engine| = %.2e\n", k,
                  path == LatticePath::Im2col ? "im2col" : "edges",
                  (got - expected).cwiseAbs().maxCoeff());
    }
  }
}

TEST(NetworkForward, MatchesEnginePaper) {
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Paper;
  const Model m = withRandomBiases(initRandomModel(arch, 37), 38);
  EXPECT_EQ(m.header.position_scale_m, 5.0);
  EXPECT_EQ(m.header.count_scale, 1.0);
  const Engine engine(m);
  std::mt19937 rng(39);
  for (int k = 0; k < 3; ++k) {
    const Graph g = engine.graphBuilder().build(randomScene(rng, 2 + 2 * k, 1 + k));
    ASSERT_EQ(g.schema, GraphSchema::Paper);
    MapF expected;
    engine.forward(g, expected);
    Network<float> net(m);
    Workspace<float> ws;
    net.forward(g, ws);
    ASSERT_EQ(ws.map().size(), kMapCells);
    const Eigen::Map<const MapF> got(ws.map().data(), kMapSize, kMapSize);
    EXPECT_TRUE(test::matricesNear(got, expected, 1e-5)) << "scene " << k;
    std::printf("[forward] 2d paper scene %d: max |net - engine| = %.2e\n", k,
                (got - expected).cwiseAbs().maxCoeff());
  }
}

TEST(NetworkForward, MatchesEngine1d) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const Model m = withRandomBiases(initRandomModel(arch, 34), 35);
  const Engine engine(m);
  std::mt19937 rng(36);
  for (int k = 0; k < 5; ++k) {
    const Graph g = engine.graphBuilder().build(randomScene(rng, k, 2));
    Network<float> net(m);
    Workspace<float> ws;
    net.forward(g, ws);
    EXPECT_NEAR(ws.score(), engine.forwardScore(g), 1e-5) << "scene " << k;
    std::printf("[forward] 1d scene %d: |net - engine| = %.2e\n", k,
                std::abs(ws.score() - engine.forwardScore(g)));
  }
}

TEST(NetworkModel, RoundTripsThroughModelFileAndRunsInEngine) {
  const Model m = withRandomBiases(initRandomModel(ArchitectureOptions{}, 41), 42);
  Network<float> net(m);
  const Model back = net.toModel();
  EXPECT_EQ(back.header, m.header);
  ASSERT_EQ(back.tensors.size(), m.tensors.size());
  for (const auto& [name, t] : m.tensors) {
    EXPECT_EQ(back.tensor(name).dims, t.dims) << name;
    EXPECT_EQ(back.tensor(name).data, t.data) << name;
  }
  // Change the parameters, save, load, run in the engine: the same map as the network's.
  for (float& v : net.parameters()) v *= 0.9f;
  net.refresh();
  const Model loaded = loadModelFromBytes(saveModelToBytes(net.toModel()));
  const Engine engine(loaded);
  std::mt19937 rng(43);
  const Graph g = engine.graphBuilder().build(randomScene(rng, 3, 2));
  MapF expected;
  engine.forward(g, expected);
  Workspace<float> ws;
  net.forward(g, ws);
  EXPECT_TRUE(test::matricesNear(Eigen::Map<const MapF>(ws.map().data(), kMapSize, kMapSize),
                                 expected, 1e-5));
}

TEST(NetworkModel, RejectsMismatchedGraphsAndHeaders) {
  Network<float> net(initRandomModel(ArchitectureOptions{}, 51));
  GraphGeometry geo;
  geo.with_grid = false;
  std::mt19937 rng(52);
  const Graph g1 = GraphBuilder(geo).build(randomScene(rng, 2, 1));
  Workspace<float> ws;
  EXPECT_THROW(net.forward(g1, ws), ConfigError);
  const Graph g2 = GraphBuilder(GraphGeometry{}).build(randomScene(rng, 2, 1));
  EXPECT_THROW(net.loss(Sample{&g2, nullptr, 0.0f}, ws), ConfigError);  // no target map
  ModelHeader h = net.header();
  h.version = "trained-run-1";
  h.trained = true;
  EXPECT_NO_THROW(net.setHeader(h));
  EXPECT_EQ(net.toModel().header.version, "trained-run-1");
  h.num_bases = 4;
  EXPECT_THROW(net.setHeader(h), ConfigError);
}

// Widening adds inputs to a static model; the paper schema is another graph, so no model of
// schema 1 or 2 becomes one of schema 3 or back, and the message names both schemas.
TEST(WidenToSchema, RefusesToAndFromThePaperSchema) {
  ArchitectureOptions arch;
  const Model st = initRandomModel(arch, 61);
  arch.schema = GraphSchema::Paper;
  const Model paper = initRandomModel(arch, 62);
  const auto refusal = [](const Model& m, GraphSchema to) {
    try {
      (void)widenToSchema(m, to);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no refusal");
  };
  const std::string to_paper = refusal(st, GraphSchema::Paper);
  EXPECT_NE(to_paper.find("graph schema 1 (static, 21 node features)"), std::string::npos)
      << to_paper;
  EXPECT_NE(to_paper.find("schema 3 (paper, 21 node features)"), std::string::npos) << to_paper;
  const std::string from_paper = refusal(paper, GraphSchema::Dynamic);
  EXPECT_NE(from_paper.find("graph schema 3 (paper"), std::string::npos) << from_paper;
  EXPECT_NE(from_paper.find("schema 2 (dynamic"), std::string::npos) << from_paper;
  EXPECT_NE(refusal(paper, GraphSchema::Static), "no refusal");
  EXPECT_EQ(widenToSchema(paper, GraphSchema::Paper).header, paper.header);
}

}  // namespace
}  // namespace sngnn2d::training
