# Plots of a `deepimage bench --out DIR` report, drawn with matplotlib from DIR/bench.json.
# The deepimage binary embeds this script and runs it as: python3 -c SCRIPT bench.json DIR
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402


def lfb_figure(report, out):
    """Fig 3.11: capture + resolve time against total fragments, one series per LFB layout."""
    points = report.get("lfb_points", [])
    if not points:
        return None
    # x is the view's fragment count: brute force keeps only its layers, so the most any
    # layout captured is the true count.
    total = {}
    for p in points:
        key = (p["scene"], p["view"])
        total[key] = max(total.get(key, 0), p["fragments"])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for layout in sorted({p["lfb"] for p in points}):
        ps = sorted((p for p in points if p["lfb"] == layout),
                    key=lambda p: total[(p["scene"], p["view"])])
        ax.plot([total[(p["scene"], p["view"])] / 1e6 for p in ps],
                [p["capture_ms"] + p["resolve_ms"] for p in ps], marker="o", label=layout)
    ax.set_xlabel("total fragments (millions)")
    ax.set_ylabel("capture + resolve (ms, median)")
    ax.set_title("LFB layouts: time against fragments (Fig 3.11)")
    ax.grid(alpha=0.3)
    ax.legend()
    return save(fig, out, "lfb-time-vs-fragments.png")


def sort_figure(report, out):
    """Fig 3.12: sort kernels against depth complexity (random lists of n fragments)."""
    points = report.get("sort_sweep", [])
    if not points:
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for kernel in dict.fromkeys(p["kernel"] for p in points):
        ps = [p for p in points if p["kernel"] == kernel]
        ax.plot([p["n"] for p in ps], [max(p["ns_per_list"], 0.1) / p["n"] for p in ps],
                marker=".", label=kernel)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("fragments per pixel (depth complexity)")
    ax.set_ylabel("ns per fragment (median)")
    ax.set_title("Sort kernels against depth complexity (Fig 3.12)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return save(fig, out, "sort-kernels.png")


def histogram_figure(report, out):
    """Fig 4.6: per-view depth-complexity histograms."""
    hists = report.get("histograms", [])
    if not hists:
        return None
    cols = 3
    rows = (len(hists) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.8 * rows), squeeze=False)
    for ax, h in zip(axes.flat, hists):
        counts = h["pixels"]
        ax.bar(range(1, len(counts)), counts[1:], width=1.0)
        ax.set_yscale("log")
        ax.set_title(f'{h["scene"]} {h["view"]} (peak {len(counts) - 1})', fontsize=9)
        ax.set_xlabel("depth complexity", fontsize=8)
        ax.set_ylabel("pixels", fontsize=8)
    for ax in list(axes.flat)[len(hists):]:
        ax.axis("off")
    fig.suptitle("Depth-complexity histograms (Fig 4.6)")
    return save(fig, out, "depth-histograms.png")


def technique_figure(report, out):
    """Tables 5.2/5.3 as bars: total time per technique, peers included, for each view."""
    # A peer that did not run (the GL peer past its time limit) has no time to draw.
    rows = [r for r in report.get("rows", []) if not r.get("skipped")]
    if not rows:
        return None
    for r in rows:  # --visibility rows: the technique with its shading
        r["technique"] += f' {r["shading"]}' if r.get("shading") else ""
    views = list(dict.fromkeys(f'{r["scene"]} {r["view"]}' for r in rows))
    techniques = list(dict.fromkeys(r["technique"] for r in rows))
    fig, ax = plt.subplots(figsize=(max(7, 1.3 * len(views)), 4.5))
    width = 0.8 / len(techniques)
    for i, t in enumerate(techniques):
        values = []
        for v in views:
            match = [r for r in rows if r["technique"] == t and f'{r["scene"]} {r["view"]}' == v]
            values.append(match[0]["total_ms"] if match else 0)
        ax.bar([j + i * width for j in range(len(views))], values, width, label=t)
    ax.set_xticks([j + 0.4 - width / 2 for j in range(len(views))])
    ax.set_xticklabels(views, rotation=30, ha="right", fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("total ms (median)")
    ax.set_title("Techniques and peers: render time per view (Tables 5.2/5.3)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, axis="y")
    return save(fig, out, "techniques.png")


def approx_figure(report, out):
    """bench --table approx: error (PSNR against the exact image) against resolve time, a panel
    per view; dashed lines mark the exact resolves of the same capture."""
    views = report.get("approx_views", [])
    if not views:
        return None
    cols = min(3, len(views))
    rows = (len(views) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3.8 * rows), squeeze=False)
    for ax, v in zip(axes.flat, views):
        for r in v["rows"]:
            psnr = r["error"]["psnr"]
            psnr = 100.0 if psnr is None else min(psnr, 100.0)  # equal images: off the top
            ax.scatter(r["resolve_ms"], psnr, s=18)
            ax.annotate(r["technique"], (r["resolve_ms"], psnr), fontsize=6,
                        xytext=(3, 2), textcoords="offset points")
        ax.axvline(v["exact_resolve_ms"], ls="--", color="k", lw=0.8, label="BMA-RBS-L")
        ax.axvline(v["rbsg_resolve_ms"], ls=":", color="k", lw=0.8, label="RBS-G")
        ax.set_xscale("log")
        ax.set_title(f'{v["scene"]} {v["view"]} (peak {v["peak"]})', fontsize=9)
        ax.set_xlabel("resolve ms (median)", fontsize=8)
        ax.set_ylabel("PSNR dB vs exact", fontsize=8)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6, loc="lower right")
    for ax in list(axes.flat)[len(views):]:
        ax.axis("off")
    fig.suptitle("Approximate OIT: error against resolve time (same capture)")
    return save(fig, out, "approx-error-vs-time.png")


def save(fig, out, name):
    fig.tight_layout()
    path = os.path.join(out, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    with open(sys.argv[1]) as f:
        report = json.load(f)
    out = sys.argv[2]
    for figure in (technique_figure, lfb_figure, sort_figure, histogram_figure, approx_figure):
        path = figure(report, out)
        if path:
            print("wrote", path)


main()
