#!/usr/bin/env python3
"""Side-by-side speed of two tuvcast binaries (e.g. before and after a change), interleaved.

The machine is noisy (2 shared cores), so one run of each proves little. This alternates the
two binaries for several rounds (the order flips every round), takes each case's GPU-timestamp
median per run, and reports per case the median over rounds of each binary and the median of
the per-round ratios B/A: a ratio taken side by side, in the same minute, on the same cores.

    benches/compare_binaries.py OLD_BINARY NEW_BINARY [--rounds 5] [--repeat 7]

Both binaries must have `bench accel` (or the older `bench --suite accel`) with --json.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def accel_cmd(binary, json_path, scenes, kernels, repeat):
    flags = ["--scenes", scenes, "--kernels", kernels, "--crossover", "--repeat", str(repeat),
             "--json", json_path]
    # `bench accel` since the subcommand split; `bench --suite accel` before it.
    help_text = subprocess.run([binary, "bench", "--help"], capture_output=True, text=True).stdout
    sub = ["bench", "accel"] if "accel" in help_text and "--suite" not in help_text else [
        "bench", "--suite", "accel"]
    return [binary] + sub + flags


def kernel_cmd(binary, json_path, triangles, width, height, repeat):
    help_text = subprocess.run([binary, "bench", "--help"], capture_output=True, text=True).stdout
    sub = ["bench", "kernel"] if "--suite" not in help_text else ["bench", "--suite", "kernel"]
    return [binary] + sub + ["--method", "mt97", "--triangles", triangles, "--width", str(width),
                             "--height", str(height), "--repeat", str(repeat), "--json", json_path]


def run(cmd):
    env = dict(os.environ, WGPU_ADAPTER_NAME=os.environ.get("WGPU_ADAPTER_NAME", "llvmpipe"))
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)


def rows(json_path):
    d = json.load(open(json_path))
    out = {}
    for r in d["rows"]:
        if "kernel" in r:  # bench accel
            key = (r["scene"], r.get("accel", "bvh"), r["kernel"])
            out[key] = r["median_gpu_ms"]
        else:  # bench kernel
            key = (f"sphere-{r['triangles']}", "none", r["method"])
            out[key] = r.get("median_gpu_ms") or r["median_ms"]
    return out, d.get("adapter", "?")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--scenes", default="sphere-1k,sphere-100k,soup-100k,sphere-1m")
    ap.add_argument("--kernels", default="plain,subgroup,quad")
    ap.add_argument("--brute-triangles", default="1000,10000",
                    help="UV-sphere sizes for the brute-force kernel ('' to skip)")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    samples = {}  # key -> {"old": [...], "new": [...]}
    adapter = "?"
    for r in range(args.rounds):
        order = [("old", args.old), ("new", args.new)]
        if r % 2:
            order.reverse()
        for name, binary in order:
            jobs = [accel_cmd(binary, f"{tmp}/{name}-a.json", args.scenes, args.kernels,
                              args.repeat)]
            if args.brute_triangles:
                jobs.append(kernel_cmd(binary, f"{tmp}/{name}-k.json", args.brute_triangles,
                                       512, 384, max(3, args.repeat // 2)))
            for cmd in jobs:
                run(cmd)
                got, adapter = rows(cmd[-1])
                for k, v in got.items():
                    samples.setdefault(k, {"old": [], "new": []})[name].append(v)
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)
    print(f"adapter: {adapter}; {args.rounds} interleaved rounds, GPU-timestamp medians "
          f"of {args.repeat} renders per run")
    print("| scene | accel | kernel | old ms | new ms | new/old (median of rounds) |")
    print("|---|---|---|---:|---:|---:|")
    for k in sorted(samples):
        s = samples[k]
        n = min(len(s["old"]), len(s["new"]))
        if n == 0:
            continue
        ratios = [s["new"][i] / s["old"][i] for i in range(n)]
        print(f"| {k[0]} | {k[1]} | {k[2]} | {statistics.median(s['old']):.1f} | "
              f"{statistics.median(s['new']):.1f} | {statistics.median(ratios):.3f} "
              f"({min(ratios):.2f}–{max(ratios):.2f}) |")


if __name__ == "__main__":
    main()
