#!/usr/bin/python3
"""One 73 x 73 map: this engine against PyTorch on the same CPU, in one invocation (issue 16).

    /usr/bin/python3 bench/torch_compare.py [--build build] [--model models/sngnn2d.model]
                                           [--runs 200] [--rounds 5] [--smoke]

Needs Debian's python3-torch and libopenblas0-pthread (`bash scripts/install-deps.sh --bench`, or
SNGNN2D_BENCH_DEPS=1), and `bench_engine` and `sngnn2d` built in --build.
Use /usr/bin/python3: Debian's torch is not visible to a pyenv or venv interpreter.

The architecture (widths, bases, grid side, transposed convolutions, activations) and the weights
are read from the model file (format: engine/include/sngnn2d/model.hpp), so the comparison follows
the model. Three timings of one forward pass (batch 1, torch.set_num_threads(1), no autograd):

  (a) PyTorch's fastest path for the same work: the grid lattice (self + 8 neighbours of an
      N x N grid) written as N x N 3x3 convolutions, then the transposed convolutions. The best of
      eager NCHW, eager channels_last and a traced, frozen TorchScript module
      (torch.jit.optimize_for_inference: oneDNN) is used.
  (b) the full R-GCN model as PyTorch would run it, on the graph of a 5-human scene (the edge
      counts per relation come from `sngnn2d graph --model`; grid edges are the exact lattice,
      entity edges are placed at random with those counts, mean-normalised per destination):
      (b1) per relation gather + index_add_ + matmul (PyG's RGCNConv way), (b2) torch.sparse.mm
      per relation. The faster of the two is the ratio's denominator.
  ours: bench_engine's BM_Forward/5 (the same model, SNGNN2D_BENCH_MODEL) run between the rounds.

Each round times every variant over --runs calls and keeps the median; the figure is the median
of the rounds' medians (rounds interleave the variants, so background load hits all alike). CPU
time of the calling thread is the primary figure (the machine is often shared); wall time is
printed beside it. Before timing, (a) and (b) are checked to compute the same grid output when
the entity edges are removed, so the two PyTorch models are the same network.
"""

import argparse
import json
import math
import os
import random
import statistics
import struct
import subprocess
import sys
import tempfile
import time
import warnings

# PyTorch's matrix products go through libblas.so.3. Debian's default alternative is the reference
# BLAS, which makes every matmul of PyTorch (and its non-oneDNN convolutions) 10 to 15 times slower
# than OpenBLAS; PyTorch's fastest path on this CPU is with OpenBLAS. When libopenblas0-pthread is
# installed, this script re-runs itself with it (for this process only, the system's alternative
# is left alone), one OpenBLAS thread; --reference-blas keeps whatever libblas.so.3 is.
OPENBLAS_DIR = "/usr/lib/x86_64-linux-gnu/openblas-pthread"
if ("--reference-blas" not in sys.argv and os.path.exists(os.path.join(OPENBLAS_DIR, "libblas.so.3"))
        and os.environ.get("SNGNN2D_TORCH_COMPARE_BLAS") is None):
    env = dict(os.environ, SNGNN2D_TORCH_COMPARE_BLAS="openblas", OPENBLAS_NUM_THREADS="1",
               LD_LIBRARY_PATH=":".join(x for x in [OPENBLAS_DIR, os.environ.get("LD_LIBRARY_PATH")]
                                        if x))
    os.execve(sys.executable, [sys.executable] + sys.argv, env)
BLAS = os.environ.get("SNGNN2D_TORCH_COMPARE_BLAS", "system libblas.so.3")
os.environ.setdefault("OMP_NUM_THREADS", "1")

try:
    import torch
    import torch.nn.functional as F
except ImportError:
    sys.exit("torch_compare: no torch module: apt-get install python3-torch (Debian), and run "
             "with /usr/bin/python3")

# The static/dynamic schema's relation order (engine/include/sngnn2d/graph.hpp, Relation).
RELATIONS = [
    "human->room", "room->human", "object->room", "room->object", "wall->room", "room->wall",
    "human-human", "human->object", "object->human", "human->grid", "grid->human",
    "object->grid", "grid->object", "wall->grid", "grid->wall",
    "grid self", "grid from ahead", "grid from behind", "grid from left", "grid from right",
    "grid from ahead-left", "grid from ahead-right", "grid from behind-left",
    "grid from behind-right"]
FIRST_LATTICE = RELATIONS.index("grid self")
# (di, dj) of the neighbour a lattice relation's message comes from (kLattice in graph.hpp).
LATTICE = {"grid self": (0, 0), "grid from ahead": (-1, 0), "grid from behind": (1, 0),
           "grid from left": (0, -1), "grid from right": (0, 1),
           "grid from ahead-left": (-1, -1), "grid from ahead-right": (-1, 1),
           "grid from behind-left": (1, -1), "grid from behind-right": (1, 1)}

# bench_engine's 5-human scene in spirit: 5 people, 1 object, 2 interactions, the 6-corner room
# (SocNav1 JSON: centimetres).
SCENE = {
    "identifier": "torch_compare 5 humans",
    "humans": [{"id": 1, "xPos": 120.0, "yPos": 80.0, "orientation": 30},
               {"id": 2, "xPos": -150.0, "yPos": 200.0, "orientation": -60},
               {"id": 3, "xPos": 60.0, "yPos": -220.0, "orientation": 150},
               {"id": 4, "xPos": -90.0, "yPos": -40.0, "orientation": 90},
               {"id": 5, "xPos": 250.0, "yPos": 150.0, "orientation": -120}],
    "objects": [{"id": 100, "xPos": -200.0, "yPos": -250.0, "orientation": 0}],
    "links": [[1, 2, "interact"], [4, 5, "interact"]],
    "room": [[-300, -450], [400, -450], [400, 100], [200, 100], [200, 450], [-300, 450],
             [-300, -450]],
    "robot": {"id": 0},
}


def read_model(path):
    """Header (dict) and tensors (name -> float32 torch tensor) of a model file."""
    with open(path, "rb") as f:
        b = f.read()
    if b[:8] != b"SNGNNMDL":
        sys.exit(f"torch_compare: {path} is not a model file (magic)")
    version, hlen = struct.unpack_from("<II", b, 8)
    header = json.loads(b[16:16 + hlen].decode("utf-8"))
    off = 16 + hlen
    (count,) = struct.unpack_from("<I", b, off)
    off += 4
    tensors = {}
    for _ in range(count):
        (nlen,) = struct.unpack_from("<I", b, off)
        off += 4
        name = b[off:off + nlen].decode("ascii")
        off += nlen
        (rank,) = struct.unpack_from("<I", b, off)
        off += 4
        dims = struct.unpack_from(f"<{rank}I", b, off)
        off += 4 * rank
        n = math.prod(dims)
        data = torch.frombuffer(bytearray(b[off:off + 4 * n]), dtype=torch.float32)
        off += 4 * n
        tensors[name] = data.reshape(dims).clone()
    return version, header, tensors


def activation(name):
    return {"identity": lambda x: x, "elu": F.elu, "leaky_relu": F.leaky_relu, "relu": F.relu,
            "sigmoid": torch.sigmoid, "tanh": torch.tanh}[name]


class Weights:
    """The model's layers as PyTorch tensors: per-relation matrices and conv kernels."""

    def __init__(self, header, tensors):
        self.widths = header["gnn_widths"]
        self.layers = len(self.widths) - 1
        self.n = header["grid_n"]
        self.hidden = activation(header["hidden_activation"])
        self.gnn_out = activation(header["gnn_output_activation"])
        self.rel, self.self_w, self.bias, self.conv_w = [], [], [], []
        for l in range(self.layers):
            basis = tensors[f"gnn.{l}.basis"]  # [B, in, out]
            coeff = tensors[f"gnn.{l}.coeff"]  # [R, B]
            w = torch.einsum("rb,bio->rio", coeff, basis).contiguous()  # [R, in, out]
            self.rel.append(w)
            self.self_w.append(tensors[f"gnn.{l}.self"].contiguous())
            self.bias.append(tensors[f"gnn.{l}.bias"].contiguous())
            # out[i, j] += h[i + di, j + dj] @ W_r  ==  conv2d kernel [out, in, di + 1, dj + 1]
            k = torch.zeros(self.widths[l + 1], self.widths[l], 3, 3)
            for name, (di, dj) in LATTICE.items():
                k[:, :, di + 1, dj + 1] += w[RELATIONS.index(name)].t()
            k[:, :, 1, 1] += self.self_w[l].t()
            self.conv_w.append(k.contiguous())
        self.deconvs = []
        for d, spec in enumerate(header["deconvs"]):
            self.deconvs.append((tensors[f"deconv.{d}.weight"].contiguous(),
                                 tensors[f"deconv.{d}.bias"].contiguous(), spec["stride"],
                                 spec["padding"], activation(spec["activation"])))

    def act(self, l):
        return self.gnn_out if l == self.layers - 1 else self.hidden

    def deconv(self, image):
        for w, b, stride, pad, act in self.deconvs:
            image = act(F.conv_transpose2d(image, w, b, stride=stride, padding=pad))
        return image


class ConvNet(torch.nn.Module):
    """(a): the lattice as 3x3 convolutions, then the transposed convolutions."""

    def __init__(self, w):
        super().__init__()
        self.convs = torch.nn.ModuleList()
        for l in range(w.layers):
            c = torch.nn.Conv2d(w.widths[l], w.widths[l + 1], 3, padding=1)
            c.weight.data.copy_(w.conv_w[l])
            c.bias.data.copy_(w.bias[l])
            self.convs.append(c)
        self.decs = torch.nn.ModuleList()
        self.acts = []
        for wt, b, stride, pad, _ in w.deconvs:
            d = torch.nn.ConvTranspose2d(wt.shape[0], wt.shape[1], wt.shape[2], stride=stride,
                                         padding=pad)
            d.weight.data.copy_(wt)
            d.bias.data.copy_(b)
            self.decs.append(d)
        self.names = [n for n in [self._act_name(w, l) for l in range(w.layers)]]
        self.dec_names = [self._fn_name(a) for *_, a in w.deconvs]

    @staticmethod
    def _fn_name(fn):
        return {F.elu: "elu", torch.sigmoid: "sigmoid", F.relu: "relu", torch.tanh: "tanh",
                F.leaky_relu: "leaky_relu"}.get(fn, "identity")

    def _act_name(self, w, l):
        return self._fn_name(w.act(l))

    @staticmethod
    def _act(name: str, x):
        if name == "elu":
            return F.elu(x)
        if name == "sigmoid":
            return torch.sigmoid(x)
        if name == "relu":
            return F.relu(x)
        if name == "tanh":
            return torch.tanh(x)
        if name == "leaky_relu":
            return F.leaky_relu(x)
        return x

    def forward(self, x):
        for conv, name in zip(self.convs, self.names):
            x = self._act(name, conv(x))
        for dec, name in zip(self.decs, self.dec_names):
            x = self._act(name, dec(x))
        return x


def graph_counts(sngnn2d, model, tmp):
    """Node counts and edge count per relation of SCENE's graph, from `sngnn2d graph --model`."""
    path = os.path.join(tmp, "scene.jsonl")
    with open(path, "w") as f:
        f.write(json.dumps(SCENE) + "\n")
    out = subprocess.run([sngnn2d, "graph", "--scenes", path, "--model", model], check=True,
                         capture_output=True, text=True).stdout
    nodes, edges = {}, {}
    for line in out.splitlines():
        if line.startswith("scene "):
            inner = line[line.index("(") + 1:line.index(")")]
            for part in inner.split(","):
                kind, num = part.split()
                nodes[kind] = int(num)
        elif line.startswith("  ") and ":" in line:
            name, num = line.strip().rsplit(":", 1)
            edges[name.strip()] = int(num)
    return nodes, edges


def build_graph(w, nodes, edges, with_entities=True, seed=7):
    """Per-relation (src, dst, norm) index tensors: exact lattice, entity edges at random."""
    n = w.n
    ranges, first = {}, 0
    for kind in ("grid", "room", "human", "object", "wall"):
        ranges[kind] = (first, first + nodes.get(kind, 0))
        first += nodes.get(kind, 0)
    total = first
    rng = random.Random(seed)
    rels = []
    for r, name in enumerate(RELATIONS):
        if r >= FIRST_LATTICE:
            di, dj = LATTICE[name]
            src, dst = [], []
            for i in range(n):
                for j in range(n):
                    si, sj = i + di, j + dj
                    if 0 <= si < n and 0 <= sj < n:
                        src.append(si * n + sj)
                        dst.append(i * n + j)
        else:
            count = edges.get(name, 0) if with_entities else 0
            if "-" in name and "->" not in name:
                a = b = name.split("-")[0]
            else:
                a, b = name.split("->")
            sa, sb = ranges[a], ranges[b]
            src = [rng.randrange(*sa) for _ in range(count)] if sa[1] > sa[0] else []
            dst = [rng.randrange(*sb) for _ in range(count)] if sb[1] > sb[0] else []
        if not src:
            rels.append(None)
            continue
        src_t = torch.tensor(src, dtype=torch.long)
        dst_t = torch.tensor(dst, dtype=torch.long)
        deg = torch.zeros(total).index_add_(0, dst_t, torch.ones(len(dst)))
        norm = (1.0 / deg[dst_t]).unsqueeze(1)
        adj = torch.sparse_coo_tensor(torch.stack([dst_t, src_t]), norm.squeeze(1),
                                      (total, total)).coalesce()
        with warnings.catch_warnings():  # "Sparse CSR tensor support is in beta state"
            warnings.simplefilter("ignore")
            adj_csr = adj.to_sparse_csr()
        rels.append((r, src_t, dst_t, norm, adj_csr))
    return total, [x for x in rels if x is not None]


def rgcn_index_add(w, rels, h):
    for l in range(w.layers):
        out = torch.addmm(w.bias[l], h, w.self_w[l])
        for r, src, dst, norm, _ in rels:
            agg = torch.zeros(h.shape[0], h.shape[1]).index_add_(0, dst, h[src] * norm)
            out.addmm_(agg, w.rel[l][r])
        h = w.act(l)(out)
    return h


def rgcn_sparse(w, rels, h):
    for l in range(w.layers):
        out = torch.addmm(w.bias[l], h, w.self_w[l])
        for r, _, _, _, adj in rels:
            out.addmm_(torch.sparse.mm(adj, h) if adj.layout == torch.sparse_coo
                       else adj.matmul(h), w.rel[l][r])
        h = w.act(l)(out)
    return h


def rgcn_map(w, h_out):
    n = w.n
    image = h_out[:n * n].t().reshape(1, w.widths[-1], n, n)
    return w.deconv(image)


def time_calls(fn, runs):
    """Median thread CPU time and median wall time [ms] of `runs` calls."""
    cpu, wall = [], []
    for _ in range(runs):
        c0, w0 = time.thread_time_ns(), time.perf_counter_ns()
        fn()
        c1, w1 = time.thread_time_ns(), time.perf_counter_ns()
        cpu.append((c1 - c0) / 1e6)
        wall.append((w1 - w0) / 1e6)
    return statistics.median(cpu), statistics.median(wall)


def time_ours(bench_engine, model, min_time):
    """bench_engine BM_Forward/5 on the model: (cpu ms, wall ms) per forward pass."""
    env = dict(os.environ, SNGNN2D_BENCH_MODEL=model)
    out = subprocess.run([bench_engine, "--benchmark_filter=^BM_Forward/5$",
                          f"--benchmark_min_time={min_time}", "--benchmark_format=json"],
                         env=env, check=True, capture_output=True, text=True).stdout
    b = [x for x in json.loads(out)["benchmarks"] if x["name"] == "BM_Forward/5"][0]
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0}[b["time_unit"]]
    return b["cpu_time"] * scale, b["real_time"] * scale


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--build", default=os.path.join(root, "build"))
    p.add_argument("--model", default=os.path.join(root, "models", "sngnn2d.model"))
    p.add_argument("--runs", type=int, default=200, help="calls per variant per round")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--smoke", action="store_true", help="a few calls only (figures meaningless)")
    p.add_argument("--reference-blas", action="store_true",
                   help="do not switch PyTorch to OpenBLAS (the libblas.so.3 alternative as set)")
    args = p.parse_args()
    if args.smoke:
        args.runs, args.rounds = 3, 1
    bench_engine = os.path.join(args.build, "bench", "bench_engine")
    sngnn2d = os.path.join(args.build, "tools", "sngnn2d")
    for exe in (bench_engine, sngnn2d):
        if not os.access(exe, os.X_OK):
            sys.exit(f"torch_compare: {exe} not built (--build DIR)")

    torch.set_num_threads(1)
    torch.set_grad_enabled(False)
    version, header, tensors = read_model(args.model)
    if header.get("kind") != "2d" or header.get("num_relations") != len(RELATIONS):
        sys.exit("torch_compare: needs a 2d model of graph schema 1 or 2 (24 relations)")
    w = Weights(header, tensors)
    with tempfile.TemporaryDirectory() as tmp:
        nodes, edges = graph_counts(sngnn2d, args.model, tmp)
    total, rels = build_graph(w, nodes, edges)
    _, lattice_only = build_graph(w, nodes, edges, with_entities=False)
    torch.manual_seed(0)
    h0 = torch.randn(total, w.widths[0])
    grid0 = h0[:w.n * w.n].t().reshape(1, w.widths[0], w.n, w.n).contiguous()

    # (a) variants; all checked against each other and against (b) without entity edges.
    net = ConvNet(w).eval()
    ref = rgcn_map(w, rgcn_index_add(w, lattice_only, h0))
    variants_a = {"eager NCHW": (net, grid0)}
    variants_a["eager channels_last"] = (
        ConvNet(w).eval().to(memory_format=torch.channels_last),
        grid0.to(memory_format=torch.channels_last))
    frozen = torch.jit.optimize_for_inference(torch.jit.trace(ConvNet(w).eval(), grid0))
    variants_a["TorchScript frozen (oneDNN)"] = (frozen, grid0)
    for name, (m, x) in variants_a.items():
        for _ in range(3):
            y = m(x)  # warm-up (the frozen module compiles on its first calls)
        err = (y.contiguous() - ref).abs().max().item()
        if err > 1e-4:
            sys.exit(f"torch_compare: (a) {name} differs from the R-GCN form by {err}")
    err_sparse = (rgcn_map(w, rgcn_sparse(w, rels, h0)) -
                  rgcn_map(w, rgcn_index_add(w, rels, h0))).abs().max().item()
    if err_sparse > 1e-4:
        sys.exit(f"torch_compare: (b2) sparse differs from (b1) index_add by {err_sparse}")

    timed = {f"(a) convs, {k}": (lambda m=m, x=x: m(x)) for k, (m, x) in variants_a.items()}
    timed["(b1) R-GCN, index_add"] = lambda: rgcn_map(w, rgcn_index_add(w, rels, h0))
    timed["(b2) R-GCN, torch.sparse"] = lambda: rgcn_map(w, rgcn_sparse(w, rels, h0))
    b_runs = max(3, args.runs // 4)  # (b) is several times slower
    per = {k: [] for k in timed}
    ours = []
    for _ in range(args.rounds):
        for k, fn in timed.items():
            for _ in range(3):
                fn()
            per[k].append(time_calls(fn, b_runs if k.startswith("(b") else args.runs))
        ours.append(time_ours(bench_engine, args.model, 0.01 if args.smoke else 0.5))

    def med(xs):
        return statistics.median([x[0] for x in xs]), statistics.median([x[1] for x in xs])

    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    cpu_name = "?"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu_name = line.split(":", 1)[1].strip()
                break
    print(f"torch_compare: torch {torch.__version__} (BLAS: {BLAS}), 1 thread, batch 1; {cpu_name}, "
          f"{os.cpu_count()} CPUs, load average {load}")
    print(f"model {os.path.relpath(args.model, root)} (format v{version}): gnn_widths "
          f"{w.widths}, grid {w.n}x{w.n}, deconvs "
          f"{[(d['out_channels'], d['kernel'], d['stride']) for d in header['deconvs']]}")
    print(f"graph: {total} nodes {nodes}, {sum(len(r[1]) for r in rels)} edges in {len(rels)} "
          f"relations; {args.rounds} rounds x {args.runs} calls ((b): {b_runs}), medians")
    o_cpu, o_wall = med(ours)
    print(f"{'':40s} {'cpu ms':>8s} {'wall ms':>8s} {'ours faster':>12s}")
    print(f"{'ours (bench_engine BM_Forward/5)':40s} {o_cpu:8.3f} {o_wall:8.3f}")
    best = {}
    for k, xs in per.items():
        c, wl = med(xs)
        print(f"{k:40s} {c:8.3f} {wl:8.3f} {c / o_cpu:11.2f}x")
        g = k[:2] if k.startswith("(a") else "(b"
        best[g] = min(best.get(g, (1e9, 1e9)), (c, wl))
    a, b = best["(a"], best["(b"]
    print(f"ratio (cpu): PyTorch fastest path / ours = {a[0] / o_cpu:.2f}x (target >= 3), "
          f"PyTorch R-GCN / ours = {b[0] / o_cpu:.2f}x (target >= 10)")
    print(f"ratio (wall): {a[1] / o_wall:.2f}x, {b[1] / o_wall:.2f}x")


if __name__ == "__main__":
    main()
