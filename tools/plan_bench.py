#!/usr/bin/env python3
"""Planner benchmark (issue 4): plans the four test paths on a clip set with the CLI and prints
a Markdown table of deviation, walk length and planning time (median of --runs runs).

usage: plan_bench.py BIN NAME --asf S --amc A... [-- extra plan options]
"""
import json, statistics, subprocess, sys
from pathlib import Path

PATHS = ["line", "corner", "s", "circle"]
DESCRIBED = {
    "line": "straight line, 8 m",
    "corner": "90° corner, 4 m + 4 m",
    "s": "S curve, two arcs of radius 3 m (9.4 m)",
    "circle": "circle of radius 3 m (18.8 m)",
}


def main():
    binary, name, *rest = sys.argv[1:]
    runs = 3
    if "--runs" in rest:
        i = rest.index("--runs")
        runs = int(rest[i + 1])
        del rest[i : i + 2]
    here = Path(__file__).parent / "paths"
    print(f"### {name}\n")
    print("| path | mean cm | max cm | walk s | plan ms (median of %d) | × real time | expanded | notes |" % runs)
    print("|---|---|---|---|---|---|---|---|")
    for p in PATHS:
        out = []
        for _ in range(runs):
            r = subprocess.run([binary, "plan", *rest, "--path", str(here / f"{p}.json"), "--json"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                print(f"| {DESCRIBED[p]} | failed: {r.stderr.strip()} |||||||")
                break
            out.append(json.loads(r.stdout))
        if not out:
            continue
        j = out[0]
        ms = statistics.median(o["stats"]["ms"] for o in out)
        walk_s = j["frames"] / j["fps"]
        notes = "; ".join(j["notes"]) or ""
        print(f"| {DESCRIBED[p]} | {j['mean_deviation_cm']:.1f} | {j['max_deviation_cm']:.1f} | {walk_s:.1f} | "
              f"{ms:.0f} | {walk_s * 1000 / ms:.0f}× | {j['stats']['expanded']} | {notes} |")
    print()


if __name__ == "__main__":
    main()
