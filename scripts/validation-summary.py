#!/usr/bin/env python3
"""Writes reports/validation-summary.md from the shipped reports.

Run after `cargo run --release --bin validate scenarios --out reports`:

    python3 scripts/validation-summary.py

It reads every reports/<scenario>/report.json (the standard library only)
and writes the tables of predictions against outcomes, the escape
thresholds per swept cage set by mode, and the stretching sweeps.
"""

import datetime
import glob
import json
import os
import platform
import subprocess

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
# The targets of the escape thresholds, in critical distances.
TARGET = {2: 1.03, 3: 1.10}


def ratio(x):
    return "–" if x is None else f"{x:.3f}"


def rustc():
    try:
        return subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "rustc (unknown)"


def main():
    reports = []
    for path in sorted(glob.glob(os.path.join(ROOT, "reports", "*", "report.json"))):
        with open(path) as f:
            reports.append(json.load(f))
    total = sum(r["trials"] for r in reports)
    violations = sum(len(r["violations"]) for r in reports)
    out = []
    w = out.append
    w("# Validation of every shipped scenario\n")
    w("`cargo run --release --bin validate scenarios --out reports`, default `[physics]` and")
    w("`[trials]` (3 s trials at 240 Hz; random pushes of 3 object sizes / s², 70% of each along")
    w("the solver's escape motion, in `fixed` and `squeeze` modes; the escape search in `guided`")
    w("(squeezing) and `guided_fixed` (fixed fingers) modes, up to 9 s; 4 trials per placement")
    w("and mode; 16 uniform placements; 8 swept")
    w("separations for each of the 8 strongest cage sets, and a fixed-finger sweep of each")
    w("stretching set). Point-finger scenarios are simulated, and solved, with fingers of 1% of")
    w("the object's size. Each scenario's own `report.md`, `report.json`, `escape-rate.svg` and")
    w("`placements.svg` are in its folder here; this page is written from them by")
    w("`python3 scripts/validation-summary.py`.\n")
    w(f"Machine: {platform.machine()} Linux VM, {os.cpu_count()} cores; {rustc()}, release profile.")
    w(f"Date: {datetime.date.today().isoformat()}.\n")
    w("## Predictions against outcomes\n")
    w(f"**{violations} violations in {total:,} trials.** A violation is a clearly caged placement")
    w("that escaped: by squeezing (d < δ* − τ) in any mode, or, for fixed fingers, by stretching")
    w("(d > σ* + τ).\n")
    w("| scenario | D | finger radius | trials | violations | confirmed (escape) | confirmed (replay) | held though clearly free | unconfirmed | borderline | invalid | deepest replay penetration (radii) | trials/s | [expect] |")
    w("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    fixed_free = fixed_held = search_free = search_held = 0
    for r in reports:
        ok = "ok" if not r["failures"] else "FAILED"
        w(f"| {r['scenario']} | {r['dimension']} | {r['finger_radius']:.4g} | {r['trials']} | "
          f"{len(r['violations'])} | {r['confirmed_by_escape']} | {r['confirmed_by_replay']} | "
          f"{r.get('held_free', r['unconfirmed'])} | {r['unconfirmed']} | {r['borderline']} | {100 * r['invalid_share']:.1f}% | "
          f"{r['replay_max_penetration']:.3f} | {r['timings']['trials_per_second']:.0f} | {ok} |")
        for t in r["records"]:
            if t["mode"] == "fixed" and t["class"] == "clearly_free" and t["outcome"] != "invalid":
                fixed_free += 1
                fixed_held += t["outcome"] == "held"
            if t["mode"] == "guided_fixed" and t["class"] == "clearly_free" and t["outcome"] != "invalid":
                search_free += 1
                search_held += t["outcome"] == "held"
    fixed_replays = [p for r in reports for p in r["replays"] if p.get("kind") == "fixed"]
    fixed_clear = sum(p["confirmed"] for p in fixed_replays)
    fixed_deepest = max((p["max_penetration"] for p in fixed_replays), default=0.0)
    fixed_placements = sum(
        len({t["placement"] for t in r["records"]
             if t["mode"] == "fixed" and t["class"] == "clearly_free"})
        for r in reports)
    w("")
    w("\"Confirmed (escape)\": clearly free trials that escaped. \"Confirmed (replay)\": clearly")
    w("free placements whose escape path replayed clear (squeezing, stretching and")
    w("fixed-separation paths). \"Held though clearly free\": physics did not find the escape.")
    w("\"Unconfirmed\": held, and the placement's escape of the trial's kind (fixed-separation for")
    w("fixed fingers, squeezing otherwise) did not replay clear either. With fixed fingers a")
    w("placement is clearly free only when it is neither a squeezing nor a stretching cage, by")
    w(f"more than τ: of {fixed_free:,} such valid fixed trials {fixed_held:,} held "
      f"({100 * fixed_held / max(1, fixed_free):.1f}%): the escape exists in theory at the fixed")
    w("separation, and random pushes did not find it; the escape search along a fixed-separation")
    w(f"path (`guided_fixed`) held in {search_held:,} of {search_free:,} such trials "
      f"({100 * search_held / max(1, search_free):.1f}%). Of the "
      f"{fixed_placements:,} clearly free fixed placements, {len(fixed_replays):,} got a")
    w(f"fixed-separation escape path from the planner and {fixed_clear:,} of those replayed clear")
    w(f"(deepest penetration {fixed_deepest:.3f} finger radii).\n")
    for key, title in (("held_free_by_mode", "Held clearly free trials"),
                       ("unconfirmed_by_mode", "Unconfirmed trials")):
        by_mode = {}
        for r in reports:
            for mode, n in r.get(key, {}).items():
                by_mode[mode] = by_mode.get(mode, 0) + n
        w(f"{title} by cause (the mode they ran in): "
          + (", ".join(f"{n:,} {m}" for m, n in sorted(by_mode.items())) or "none") + ".\n")
    w("## Escape thresholds\n")
    w("For each swept cage set: the smallest separation that escaped, over all modes and per")
    w("mode (random pushes `fixed` and `squeeze`; the escape search `guided`, squeezing, and")
    w("`guided_fixed`, fixed fingers along a fixed-separation escape path), and the largest that")
    w("held, as multiples of δ*. The sweep's grid above δ* is 1.002, 1.019, 1.052, 1.102, 1.169,")
    w("1.252 (widened about the grasp's midpoint, or by one finger where that pushes a finger into")
    w("the object). Targets: ≤ 1.03 δ* planar, ≤ 1.10 δ* polyhedral.\n")
    w("| scenario | set | δ* | swept trials | smallest escape | fixed | squeeze | guided | guided_fixed | largest hold | target | |")
    w("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    met = swept = 0
    misses = []
    for r in reports:
        limit = TARGET[r["dimension"]]
        for c in r["cage_sets"]:
            if c["critical_distance"] is None or c["trials"] == 0:
                continue
            swept += 1
            m = c["min_escaped_ratio"]
            by = c.get("min_escaped_ratio_by_mode", {})
            hit = m is not None and m <= limit
            met += hit
            if not hit:
                misses.append(f"{r['scenario']} set {c['id']} ({ratio(m)})")
            w(f"| {r['scenario']} | {c['id']} | {c['critical_distance']:.4f} | {c['trials']} | "
              f"{ratio(m)} | {ratio(by.get('fixed'))} | {ratio(by.get('squeeze'))} | "
              f"{ratio(by.get('guided'))} | {ratio(by.get('guided_fixed'))} | "
              f"{ratio(c['max_held_ratio'])} | ≤ {limit} | "
              f"{'met' if hit else 'missed'} |")
    w("")
    w(f"{met} of {swept} swept cage sets meet the target ({100 * met / max(1, swept):.0f}%); "
      f"missed: {', '.join(misses) if misses else 'none'}.\n")
    stretching = [(r, t) for r in reports for t in r.get("stretching_sets", []) if t["trials"] > 0]
    if stretching:
        w("## Stretching sweeps\n")
        w("Fixed fingers from each stretching set's widest grasp inwards to 0.7 σ*: a stretching")
        w("cage above σ*, so escapes should stay below σ* (a hold below σ* may be a squeezing cage).\n")
        w("| scenario | set | σ* | swept trials | widest escape | narrowest hold |")
        w("|---|---:|---:|---:|---:|---:|")
        for r, t in stretching:
            sigma = "−∞" if t["critical_distance"] is None else f"{t['critical_distance']:.4f}"
            w(f"| {r['scenario']} | s{t['id']} | {sigma} | {t['trials']} | "
              f"{ratio(t['max_escaped_ratio'])} | {ratio(t['min_held_ratio'])} |")
        w("")
    text = "\n".join(out)
    target = os.path.join(ROOT, "reports", "validation-summary.md")
    tmp = target + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, target)
    print(target)


if __name__ == "__main__":
    main()
