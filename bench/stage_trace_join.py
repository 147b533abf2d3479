#!/usr/bin/python3
"""Per-stage delivery breakdown from bench_component's trace and a traced node's (issue 16).

    python3 bench/stage_trace_join.py BENCH_TRACE NODE_STDERR

BENCH_TRACE: the file SNGNN2D_BENCH_TRACE named (lines "B seq send_start send_end arrival engine_us
taken_us"). NODE_STDERR: the stderr of a node built with bench/stage_trace.patch and run with
SNGNN2D_STAGE_TRACE=1 (lines "L seq listener_start received queued" and "W seq worker_start
engine_end filled written"). All times are CLOCK_MONOTONIC [us], which both processes share.
docs/performance.md ("Delivery breakdown") has the recipe and the figures.
"""
import sys

bench, listener, worker = {}, {}, {}
for line in open(sys.argv[1]):
    p = line.split()
    if len(p) == 7 and p[0] == "B":
        bench[int(p[1])] = list(map(float, p[2:]))
for line in open(sys.argv[2]):
    p = line.split()
    if len(p) == 5 and p[0] == "L":
        listener[int(p[1])] = list(map(float, p[2:]))
    if len(p) == 6 and p[0] == "W":
        worker[int(p[1])] = list(map(float, p[2:]))
names = ["scene write -> node listener", "listener: take (deserialise)",
         "listener: convert, validate, queue", "queue -> worker dequeue", "engine (worker)",
         "cost + message fill", "node's map write() call", "write() returned -> reader took it",
         "reader took it -> bench callback", "end to end"]
stages = {k: [] for k in names}
for seq, (t0, _t1, arrival, _engine, taken) in bench.items():
    if seq not in listener or seq not in worker:
        continue
    ls, rc, q = listener[seq]
    ws, we, wf, ww = worker[seq]
    for k, v in zip(names, [ls - t0, rc - ls, q - rc, ws - q, we - ws, wf - we, ww - wf,
                            t0 + taken - ww, arrival - (t0 + taken), arrival - t0]):
        stages[k].append(v)


def quantile(v, q):
    v = sorted(v)
    return v[int(q * (len(v) - 1) + 0.5)] if v else float("nan")


for k, v in stages.items():
    print(f"{k:38s} p50 {quantile(v, .5):7.1f}  p90 {quantile(v, .9):7.1f}  "
          f"p99 {quantile(v, .99):7.1f} us  (n={len(v)})")
