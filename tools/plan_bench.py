#!/usr/bin/env python3
"""Planner benchmark tables (issue 10) from `walkreach plan-bench` JSON reports.

usage: plan_bench.py NAME=report.json [NAME=report.json ...] [--scale SMALL BIG]

Prints Markdown: per library, the named paths (default search beside exact branch and bound,
one thread and several), then the random suite (how many paths meet mean <= 10 cm and
max <= 50 cm, the misses with exact's numbers beside, the speed spread); with --scale, the
larger library against the smaller on the same paths.
"""
import json
import statistics
import sys

MEAN_CM, MAX_CM = 10.0, 50.0


def fits(run):
    # A walk that could not arrive standing and walked to the path's end instead is not a
    # search that fell short: only the other notes (caps) count against it.
    notes = run.get("search_notes", run["notes"])
    return run["mean_cm"] <= MEAN_CM and run["max_cm"] <= MAX_CM and not notes


def arrived(run):
    return (run.get("ending") or {}).get("kind") == "standing"


def x(run):
    return run["walk_s"] * 1000.0 / max(run["ms"], 1e-3)


def cap_stop(run):
    """Horizons stopped at the task cap, and the largest gap the search proved for them (cm)."""
    g = run.get("guarantee", {})
    return g.get("capped", 0), g.get("capped_cm", 0.0)


def capped_cell(run):
    n, cm = cap_stop(run)
    return f"{n} ({cm:.1f} cm)" if n else "–"


def named_table(name, rep):
    g = rep["graph"]
    print(f"#### {name}: {g['clips']} clips, {g['nodes']} nodes, {g['edges']} edges, "
          f"{g['starts']} starts; tables {g['tables_ms']:.0f} ms, {g['tables_mb']:.1f} MB\n")
    print("| path | default mean / max cm | last 2 m mean / max | walk s | ms (1 thread) | × real time "
          "| expanded | capped horizons (gap) | exact mean / max cm | exact ms | f default / exact | threads ms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for p in rep["paths"]:
        if p["kind"] != "named":
            continue
        d, e, t = p["default"], p["exact"], p["threads"]
        ratio = d["f"] / e["f"] if e["f"] > 0 else float("nan")
        th = f"{t['ms']:.0f} ({t['threads']})" if t else "–"
        print(f"| {p['name']} | {d['mean_cm']:.1f} / {d['max_cm']:.1f} | {d['end_mean_cm']:.1f} / "
              f"{d['end_max_cm']:.1f} | {d['walk_s']:.1f} | {d['ms']:.0f} | {x(d):.0f}× | {d['expanded']} | "
              f"{capped_cell(d)} | "
              f"{e['mean_cm']:.1f} / {e['max_cm']:.1f} | {e['ms']:.0f} | {ratio:.3f} | {th} |")
    print()


def suite_summary(name, rep):
    runs = [p for p in rep["paths"] if p["kind"] != "named"]
    if not runs:
        return
    ok = [p for p in runs if fits(p["default"])]
    misses = [p for p in runs if not fits(p["default"])]
    xs = sorted(x(p["default"]) for p in runs)
    ms = sorted(p["default"]["ms"] for p in runs)
    end_max = max(p["default"]["end_max_cm"] for p in runs)
    print(f"{name}: {len(ok)} of {len(runs)} random paths within mean ≤ {MEAN_CM:.0f} cm and max ≤ "
          f"{MAX_CM:.0f} cm (exact: {sum(1 for p in runs if fits(p['exact']))}); real-time factor "
          f"median {statistics.median(xs):.0f}×, worst {xs[0]:.1f}×; plan ms median "
          f"{statistics.median(ms):.0f}, worst {ms[-1]:.0f}; the last 2 m: max {end_max:.1f} cm at worst; "
          f"mean of the means {statistics.mean(p['default']['mean_cm'] for p in runs):.1f} cm.\n")
    if any("ending" in p["default"] for p in runs):
        stood = sum(1 for p in runs if arrived(p["default"]))
        stood_ok = sum(1 for p in ok if arrived(p["default"]))
        print(f"Arrival (issue 11): {stood} of {len(runs)} walks end standing at the path's end "
              f"({stood_ok} of the {len(ok)} within the fit targets); the others end with both feet "
              f"on the floor near it.\n")
    skates = [p["default"]["skate"] for p in runs if p["default"].get("skate")]
    if skates:
        speed = sorted(k["contact_speed_cm_s"] for k in skates)
        slide = sorted(100 * k["sliding_share"] for k in skates)
        print(f"Feet (issue 11): weighted contact speed median {statistics.median(speed):.2f} cm/s, worst "
              f"{speed[-1]:.2f}; planted-and-sliding frames median {statistics.median(slide):.1f} %, worst "
              f"{slide[-1]:.1f} %.\n")
    gaps = sorted(cap_stop(p["default"])[1] for p in runs if cap_stop(p["default"])[0])
    if gaps:
        print(f"{len(gaps)} of the {len(runs)} plans had a horizon stopped at the task cap; the gap the "
              f"search proved for it (cm of mean deviation from that horizon's best walk): median "
              f"{statistics.median(gaps):.1f}, worst {gaps[-1]:.1f}.\n")
    if misses:
        print("| path | default mean / max cm | exact mean / max cm | exact misses too |")
        print("|---|---|---|---|")
        for p in misses:
            d, e = p["default"], p["exact"]
            # Exact within the targets but stopped by a cap is a miss of the search, not proof
            # that the library cannot follow the path.
            capped = e["mean_cm"] <= MEAN_CM and e["max_cm"] <= MAX_CM and not fits(e)
            verdict = "capped (its walk fits)" if capped else "yes" if not fits(e) else "no"
            print(f"| {p['name']} | {d['mean_cm']:.1f} / {d['max_cm']:.1f} | {e['mean_cm']:.1f} / "
                  f"{e['max_cm']:.1f} | {verdict} |")
        print()
    t = [p["threads"] for p in runs if p["threads"]]
    if t:
        # A plan that hits the search's cap stops where the budget ran out, which depends on
        # the threads: only uncapped plans must be identical.
        uncapped = [p for p in runs if p["threads"] and not p["default"]["notes"] and not p["threads"]["notes"]]
        same = all(p["threads"]["edges"] == p["default"]["edges"] for p in uncapped)
        capped = len([p for p in runs if p["threads"]]) - len(uncapped)
        tot1 = sum(p["default"]["ms"] for p in runs)
        totn = sum(p["threads"]["ms"] for p in runs)
        print(f"On {t[0]['threads']} threads: the suite took {totn:.0f} ms against {tot1:.0f} ms on one "
              f"({tot1 / max(totn, 1e-3):.2f}×); the {len(uncapped)} uncapped walks "
              f"{'are' if same else 'are NOT'} identical ({capped} capped).\n")


def scale(small, big):
    a = {p["name"]: p for p in small["paths"]}
    rows = [(p, a[p["name"]]) for p in big["paths"] if p["name"] in a]
    slow = [b["default"]["ms"] / max(s["default"]["ms"], 1e-3) for b, s in rows]
    worse = [b["name"] for b, s in rows if fits(s["default"]) and not fits(b["default"])]
    print(f"Scale ({big['graph']['clips']} clips against {small['graph']['clips']}): plan time ratio median "
          f"{statistics.median(slow):.2f}, worst {max(slow):.2f} over {len(rows)} paths; "
          f"paths within the targets on the smaller set and not on the larger: {worse or 'none'}.\n")
    print("| path | small mean / max cm, ms | large mean / max cm, ms |")
    print("|---|---|---|")
    for b, s in rows:
        if b["kind"] == "named":
            print(f"| {b['name']} | {s['default']['mean_cm']:.1f} / {s['default']['max_cm']:.1f}, "
                  f"{s['default']['ms']:.0f} | {b['default']['mean_cm']:.1f} / {b['default']['max_cm']:.1f}, "
                  f"{b['default']['ms']:.0f} |")
    print()


def main():
    args = sys.argv[1:]
    scale_pair = None
    if "--scale" in args:
        i = args.index("--scale")
        scale_pair = args[i + 1: i + 3]
        del args[i: i + 3]
    reports = {}
    for a in args:
        name, path = a.split("=", 1)
        reports[name] = json.load(open(path))
    first = next(iter(reports.values()))
    m = first["machine"]
    print(f"Measured on {m['cores']} cores of {m['cpu']}; horizon {first['params']['horizon_s']} s, "
          f"commit {first['params']['commit_s']} s, tolerance {first['params']['tolerance_cm']} cm, "
          f"task cap {first['params'].get('task_cap', 0)} expansions.\n")
    for name, rep in reports.items():
        named_table(name, rep)
        suite_summary(name, rep)
    if scale_pair:
        scale(reports[scale_pair[0]], reports[scale_pair[1]])


if __name__ == "__main__":
    main()
