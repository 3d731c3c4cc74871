#!/usr/bin/env python3
"""Mrays/s against triangle count for tuvcast's BVH and Embree, from the JSON the benchmarks
write (see docs/accel.md):

    python3 benches/accel_chart.py benches/results/accel-tuvcast.json benches/results/accel-embree.json docs/accel.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    tv, em, out = sys.argv[1:4]
    t = json.load(open(tv))["rows"]
    e = json.load(open(em))["rows"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, title in [(axes[0], "mrays_per_s", "wall time"), (axes[1], "mrays_per_cpu_s", "per CPU second")]:
        for family, marker in [("sphere", "o"), ("soup", "s"), ("2CylinderEngine", "*")]:
            bvh = [r for r in t if r["accel"] == "bvh" and not r["scene"].startswith("crossover")]
            for rows, label, colour in [
                ([r for r in bvh if r.get("kernel", "plain") == "quad"], "tuvcast BVH quad (lavapipe)", "C0"),
                ([r for r in bvh if r.get("kernel", "plain") == "plain"], "tuvcast BVH plain", "C9"),
                ([r for r in bvh if r.get("kernel") == "subgroup"], "tuvcast BVH subgroup", "C2"),
                (e, "Embree robust (embreex)", "C1"),
            ]:
                pts = sorted((r["triangles"], r[key]) for r in rows if r["scene"].startswith(family))
                if pts:
                    ax.plot(*zip(*pts), marker=marker, color=colour, label=f"{label}, {family}")
        plain = sorted((r["triangles"], r[key]) for r in t if r["accel"] == "none")
        if plain:
            ax.plot(*zip(*plain), marker="x", color="C7", label="tuvcast plain list (crossover)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("triangles")
        ax.set_ylabel("Mrays/s")
        ax.set_title(f"1024x768 primary rays, 2 cores: {title}")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=6.5, loc="lower left")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print_table(t, e)


def print_table(t, e):
    """The docs/accel.md table, in Markdown, on stdout."""
    emb = {r["scene"]: r for r in e}
    kernels = sorted({r.get("kernel", "plain") for r in t if r["accel"] == "bvh" and not r["scene"].startswith("crossover")})
    head = "| scene | triangles | build ms (tuvcast) | " + " | ".join(f"{k} Mrays/s (wall / per CPU-s)" for k in kernels)
    head += " | Embree build ms | Embree Mrays/s (wall / per CPU-s) | best tuvcast / Embree (wall / CPU) | nodes, tris per ray |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    scenes = []
    for r in t:
        if r["accel"] == "bvh" and not r["scene"].startswith("crossover") and r["scene"] not in scenes:
            scenes.append(r["scene"])
    for sc in scenes:
        rows = {r.get("kernel", "plain"): r for r in t if r["scene"] == sc and r["accel"] == "bvh"}
        any_r = next(iter(rows.values()))
        cells = [sc, f"{any_r['triangles']:,}", f"{any_r['build_ms']:.1f}"]
        for k in kernels:
            r = rows.get(k)
            cells.append(f"{r['mrays_per_s']:.2f} / {r['mrays_per_cpu_s']:.2f}" if r else "-")
        m = emb.get(sc)
        if m:
            best_w = max(r["mrays_per_s"] for r in rows.values())
            best_c = max(r["mrays_per_cpu_s"] for r in rows.values())
            cells += [f"{m['build_ms']:.1f}", f"{m['mrays_per_s']:.2f} / {m['mrays_per_cpu_s']:.2f}",
                      f"{best_w / m['mrays_per_s']:.2f} / {best_c / m['mrays_per_cpu_s']:.2f}"]
        else:
            cells += ["-", "-", "-"]
        cells.append(f"{any_r['nodes_per_ray']:.1f}, {any_r['triangles_per_ray']:.1f}")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
