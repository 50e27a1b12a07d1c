"""The soak's report: from ros_load.py's samples, the resident memory's slope after warm-up (a
least-squares line through the samples), latency p99 over time, the share of frames answered,
and a plot of RSS and p99 against time as SVG (no plotting library needed). Prints the figures
and the aims, each met or not; writes them as JSON."""
import argparse
import json

WARM_UP_S = 60.0  # the memory is full within a second; the allocator settles in the first minute
AIM_SLOPE_MB_PER_HOUR = 1.0  # flat: under 1 MB an hour, a few percent of the node's RSS
AIM_RSS_MB = 30.0  # the node's memory aim (docs/benchmarks-node.md)
AIM_ANSWERED = 0.99


def slope(xs, ys):
    n = len(xs)
    if n < 2:
        return float("nan")
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else float("nan")


def report(run):
    samples = run["samples"]
    warm = [s for s in samples if s["at_s"] >= min(WARM_UP_S, samples[-1]["at_s"] / 2)]
    mb_per_hour = slope([s["at_s"] / 3600 for s in warm], [s["rss_kb"] / 1024 for s in warm])
    # the same over the run's second half: whether a rise after warm-up goes on or has levelled
    late = samples[len(samples) // 2:]
    late_mb_per_hour = slope([s["at_s"] / 3600 for s in late], [s["rss_kb"] / 1024 for s in late])
    p99s = [s["p99_ms"] for s in samples]
    return {
        "seconds": samples[-1]["at_s"], "rate": run["achieved_rate"], "episodes": run["episodes"],
        "sent": run["sent"], "answered": run["answered"], "answered_share": run["answered"] / max(run["sent"], 1),
        "p99_ms": run["p99_ms"], "p99_first_ms": p99s[0], "p99_last_ms": p99s[-1], "p99_max_ms": max(p99s),
        "rss_first_mb": warm[0]["rss_kb"] / 1024, "rss_last_mb": samples[-1]["rss_kb"] / 1024,
        "rss_max_mb": max(s["rss_kb"] for s in samples) / 1024, "rss_slope_mb_per_hour": mb_per_hour,
        "rss_slope_second_half_mb_per_hour": late_mb_per_hour, "rss_at_half_mb": late[0]["rss_kb"] / 1024,
        "cpu_share": run["cpu_share"], "warm_up_s": warm[0]["at_s"], "samples": samples,
    }


def aims(r):
    return [
        (f"RSS slope after warm-up at most {AIM_SLOPE_MB_PER_HOUR} MB/h", f"{r['rss_slope_mb_per_hour']:+.2f} MB/h",
         abs(r["rss_slope_mb_per_hour"]) <= AIM_SLOPE_MB_PER_HOUR),
        (f"RSS at most {AIM_RSS_MB:.0f} MB throughout", f"{r['rss_max_mb']:.1f} MB", r["rss_max_mb"] <= AIM_RSS_MB),
        (f"at least {AIM_ANSWERED:.0%} of frames answered", f"{r['answered_share']:.2%}", r["answered_share"] >= AIM_ANSWERED),
    ]


def svg(r, width=720, height=420):
    """Two panels over the run's minutes: RSS (MB) above, p99 latency (ms) below."""
    samples = r["samples"]
    minutes = [s["at_s"] / 60 for s in samples]
    panels = [("resident memory, MB", [s["rss_kb"] / 1024 for s in samples], "#1f77b4"),
              ("latency p99 per 10 s, ms", [s["p99_ms"] for s in samples], "#d62728")]
    left, right, top, gap = 70, 20, 30, 50
    panel_h = (height - top - gap - 40) / 2
    x_max = max(minutes[-1], 1e-9)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{left}" y="18" font-size="14">srgnav_node soak: {r["seconds"] / 60:.0f} min at {r["rate"]:.0f} Hz, '
           f'{r["episodes"]} episodes</text>']
    for i, (title, values, colour) in enumerate(panels):
        y0 = top + i * (panel_h + gap)
        lo, hi = 0.0, max(values) * 1.1 or 1.0
        to_x = lambda m: left + (width - left - right) * m / x_max
        to_y = lambda v: y0 + panel_h - panel_h * (v - lo) / (hi - lo)
        out.append(f'<rect x="{left}" y="{y0}" width="{width - left - right}" height="{panel_h}" fill="none" stroke="#888"/>')
        out.append(f'<text x="{left + 5}" y="{y0 + 15}">{title}</text>')
        for frac in (0, 0.5, 1):
            v = lo + frac * (hi - lo)
            out.append(f'<text x="{left - 5}" y="{to_y(v) + 4:.1f}" text-anchor="end">{v:.1f}</text>')
        points = " ".join(f"{to_x(m):.1f},{to_y(v):.1f}" for m, v in zip(minutes, values))
        out.append(f'<polyline points="{points}" fill="none" stroke="{colour}" stroke-width="1.5"/>')
    for frac in (0, 0.25, 0.5, 0.75, 1):
        x = left + (width - left - right) * frac
        out.append(f'<text x="{x:.1f}" y="{height - 15}" text-anchor="middle">{frac * x_max:.0f}</text>')
    out.append(f'<text x="{width / 2}" y="{height - 2}" text-anchor="middle">minutes</text></svg>')
    return "\n".join(out)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("load", help="ros_load.py's output (one run, with --sample-every)")
    p.add_argument("--json", required=True)
    p.add_argument("--svg", required=True)
    args = p.parse_args()
    r = report(json.load(open(args.load))[0])
    r["aims"] = [{"aim": a, "figure": f, "met": m} for a, f, m in aims(r)]
    json.dump(r, open(args.json, "w"), indent=1)
    open(args.svg, "w").write(svg(r))
    print(f"soak: {r['seconds']:.0f} s at {r['rate']:.0f} Hz, {r['episodes']} episodes, answered {r['answered']}/{r['sent']}, "
          f"CPU {100 * r['cpu_share']:.0f}%")
    print(f"RSS: {r['rss_first_mb']:.1f} MB after {r['warm_up_s']:.0f} s warm-up, {r['rss_last_mb']:.1f} MB at the end, "
          f"max {r['rss_max_mb']:.1f} MB; slope {r['rss_slope_mb_per_hour']:+.2f} MB/h; over the second half "
          f"(from {r['rss_at_half_mb']:.1f} MB) {r['rss_slope_second_half_mb_per_hour']:+.2f} MB/h")
    print(f"p99 per 10 s: first {r['p99_first_ms']:.2f} ms, last {r['p99_last_ms']:.2f} ms, max {r['p99_max_ms']:.2f} ms; "
          f"whole run {r['p99_ms']:.2f} ms")
    for a in r["aims"]:
        print(f"aim: {a['aim']}: {a['figure']}, {'met' if a['met'] else 'not met'}")


if __name__ == "__main__":
    main()
