#!/usr/bin/env python3
"""Chapter-7 evaluation with coop_sim (issue 11): CSV + PNG plots + README in out/eval/.

Fig. 7.1 (two masters, equal speed), Fig. 7.2 (speeds 1:1.5 and 1:2), the analytic times of
thesis 5.4 beside the simulated ones, Fig. 7.3 (three slaves, centralized vs distributed),
Fig. 7.4 (1..20 slaves, both strategies and their v1 variants), baselines nearest / utility,
Table 7.1 / 7.2 analogues (features_eval, coop_feature_stability).

Two prospect modes for the masters (same for the single-master reference and the pairs):
  thesis: eq. 4.5 / 4.7 with E^l from the features found so far (the thesis' prospect function);
  nav:    --no-localizability, E^l neutral: navigation cost + E^cor only, the same information the
          nearest-frontier baseline uses (a fair comparison against that baseline).
Usage: strategy_sim_eval.py --bin PATH/coop_sim --out out/eval [--jobs 2]
       [--features-eval PATH] [--stability PATH]
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

WORLDS = ["computer_center_60x20", "technologie_fabrik"]
MASTER = ["frontier", "subareas", "dynamic"]
BASE = ["nearest", "utility"]
SLAVE = ["centralized", "distributed", "centralized_v1", "distributed_v1"]
SLAVE_COUNTS = [1, 2, 3, 4, 6, 9, 12, 16, 20]
V = 0.2  # m/s, Table 4.1


def run(binary, args):
    t0 = time.time()
    p = subprocess.run([binary] + args, capture_output=True, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        return {"error": p.stderr.strip(), "args": args}
    j = json.loads(p.stdout)
    j["wall_s"] = wall
    j["args"] = args
    return j


def write_csv(path, rows):
    """One CSV with the keys of the first row as header (nothing written for no rows)."""
    if not rows:
        return
    with open(path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        wr.writeheader()
        wr.writerows(rows)


def md_table(rows):
    """Markdown table lines of a list of dicts (keys of the first row as header)."""
    if not rows:
        return []
    return (["| " + " | ".join(str(k) for k in rows[0]) + " |", "|" + "---|" * len(rows[0])] +
            ["| " + " | ".join(str(r[k]) for k in rows[0]) + " |" for r in rows])


def masters_of(j):
    return [r for r in j["robots"] if r["role"] == "master"]


def analytic(j, t_task):
    """5.4.1 case 2: max{t_A N_A + t_task (N_A + 1), t_B N_B + t_task (N_B + 1)} with the
    simulated N and the mean movement-step time t = navigation time / N of each robot
    (5.4.2 and 5.4.3 reduce to the same expression with their own N_A, N_B)."""
    vals = []
    for r in masters_of(j):
        n = r["steps"]
        t = r["navigation_time_s"] / n if n else 0.0
        vals.append(t * n + t_task * (n + 1))
    return max(vals) if vals else 0.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", default="out/eval")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--t-task", type=float, default=10.0)
    ap.add_argument("--features-eval", default="", help="features_eval binary (Table 7.1)")
    ap.add_argument("--stability", default="", help="coop_feature_stability binary (Table 7.2)")
    ap.add_argument("--feature-pairs", type=int, default=100)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    common = ["--t-task", str(a.t_task), "--seed", "1"]
    MODES = {"thesis": [], "nav": ["--no-localizability"]}

    jobs = []  # (key, args); master keys: (strategy, world, speeds, mode[, starts])
    for mode, margs in MODES.items():
        for w in WORLDS:
            jobs.append((("single", w, "1:1", mode), ["--world", w, "--master-strategy", "single"] + margs + common))
            for s in MASTER + BASE:
                jobs.append(((s, w, "1:1", mode), ["--world", w, "--master-strategy", s, "--speeds", f"{V},{V}"] +
                             margs + common))
            for ratio, f in (("1:1.5", 1.5), ("1:2", 2.0)):
                for s in MASTER + BASE:
                    jobs.append(((s, w, ratio, mode), ["--world", w, "--master-strategy", s, "--speeds",
                                                       f"{V * f},{V}"] + margs + common))
        # two entrances (5.4.3's setting) for every strategy: master2 starts at the far end
        for s in MASTER + BASE:
            jobs.append(((s, WORLDS[0], "1:1", mode, "opposite"),
                         ["--world", WORLDS[0], "--master-strategy", s, "--starts", "opposite"] + margs + common))
    # The slave experiments: the task list of one master's plain sweep (nav mode), so the
    # slaves' figures do not depend on the master's E^l detours.
    nav = MODES["nav"]
    for w in WORLDS:
        for st in ("centralized", "distributed"):
            for n in (1, 3):
                jobs.append((("slaves", w, st, n), ["--world", w, "--masters", "1", "--master-strategy", "single",
                                                     "--slaves", str(n), "--slave-strategy", st] + nav + common))
        # the handover rules of the distributed strategy: balanced (ours, the default above),
        # the thesis' 4.3.3 idle handover only, and the Alg. 5.3 prediction alone
        for rule in ("prospect", "none"):
            jobs.append((("slaves_rule", w, rule, 3), ["--world", w, "--masters", "1", "--master-strategy", "single",
                                                        "--slaves", "3", "--slave-strategy", "distributed",
                                                        "--handover", rule] + nav + common))
    for st in SLAVE:
        for n in SLAVE_COUNTS:
            jobs.append((("sweep", WORLDS[1], st, n), ["--world", WORLDS[1], "--masters", "1", "--master-strategy",
                                                        "single", "--slaves", str(n), "--slave-strategy", st] +
                         nav + common))
    # communication through the protocol core with packet loss (retransmitted: delay, not loss)
    for loss in (0.0, 0.1, 0.3):
        jobs.append((("loss", loss), ["--world", WORLDS[0], "--master-strategy", "subareas", "--loss", str(loss)] +
                     common))
    # pictures of the partitions (Figs. 5.10-5.16 analogues)
    for s in MASTER + BASE:
        jobs.append((("png", s), ["--world", WORLDS[0], "--master-strategy", s, "--slaves", "3",
                                   "--png", os.path.join(a.out, f"partition_{s}.png")] + common))

    t0 = time.time()
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = dict(zip([k for k, _ in jobs], ex.map(lambda kv: run(a.bin, kv[1]), jobs)))
    errors = [(k, r["error"]) for k, r in results.items() if "error" in r]
    for k, e in errors:
        print(f"eval: run {k} failed: {e}", file=sys.stderr)

    # ---------------------------------------------------------------- master CSV
    rows = []
    for k, r in results.items():
        if k[0] in ("slaves", "slaves_rule", "sweep", "png", "loss") or "error" in r:
            continue
        ms = masters_of(r)
        rows.append({
            "world": k[1], "strategy": k[0], "speeds": k[2], "prospect": k[3],
            "starts": k[4] if len(k) > 4 else ("opposite" if k[0] == "dynamic" else "world"),
            "exploration_time_s": round(r["exploration_time_s"], 1),
            "analytic_time_s": round(analytic(r, a.t_task), 1),
            "coverage": round(r["coverage"], 3), "overlap_ratio": round(r["overlap_ratio"], 3),
            "steps": "/".join(str(m["steps"]) for m in ms),
            "path_length_m": "/".join(str(round(m["path_length_m"])) for m in ms),
            "navigation_time_s": "/".join(str(round(m["navigation_time_s"])) for m in ms),
            "idle_time_s": "/".join(str(round(m["idle_time_s"])) for m in ms),
            "messages": r["protocol"]["messages_sent"],
            "msg_latency_ms": round(1000 * r["protocol"]["latency_mean_s"], 1),
            "wall_s": round(r["wall_s"], 2)})
    uniq = {}
    for r in rows:  # dynamic starts opposite by default: its explicit opposite-start run is the same
        uniq.setdefault((r["world"], r["strategy"], r["speeds"], r["prospect"], r["starts"]), r)
    rows = list(uniq.values())
    write_csv(os.path.join(a.out, "masters.csv"), rows)

    def explo(s, w, sp="1:1", mode="thesis", starts=None):
        key = (s, w, sp, mode) if starts is None else (s, w, sp, mode, starts)
        r = results.get(key)
        return r["exploration_time_s"] if r and "error" not in r else float("nan")

    def res(s, w, sp="1:1", mode="thesis", starts=None):
        return results.get((s, w, sp, mode) if starts is None else (s, w, sp, mode, starts), {})

    # non-cooperative time of 5.4.2: max{t_A, t_B} * N_total (N_total = one robot's steps)
    noncoop = {}
    for w in WORLDS:
        r = results.get(("single", w, "1:1", "thesis"))
        if r and "error" not in r:
            m = masters_of(r)[0]
            t = m["navigation_time_s"] / max(1, m["steps"])
            noncoop[w] = t * m["steps"] + a.t_task * (m["steps"] + 1)

    # ---------------------------------------------------------------- slave CSV
    srows = []
    seen = set()
    for k, r in results.items():
        if k[0] not in ("slaves", "slaves_rule", "sweep") or "error" in r or k[1:] in seen:
            continue
        seen.add(k[1:])
        st = k[2] if k[0] != "slaves_rule" else f"distributed, handover {k[2]}"
        srows.append({"world": k[1], "slave_strategy": st, "slaves": k[3], "tasks": r["tasks"],
                      "slave_time_s": round(r["slave_time_s"], 1),
                      "slave_path_m": round(sum(x["path_length_m"] for x in r["robots"] if x["role"] == "slave"))})
    srows.sort(key=lambda x: (x["world"], x["slave_strategy"], x["slaves"]))
    write_csv(os.path.join(a.out, "slaves.csv"), srows)

    def stime(kind, w, st, n):
        r = results.get((kind, w, st, n))
        return r["slave_time_s"] if r and "error" not in r else float("nan")

    # ---------------------------------------------------------------- Tables 7.1 / 7.2
    t71, t72 = [], []
    if a.features_eval and os.path.exists(a.features_eval):
        # (method, features_eval arguments, thesis Table 7.1 seconds); "hough" is region growing with the
        # Hough-line variant of the stage-3 border lines, our stand-in for the Hough-based ISSA (0.56 s)
        methods = (("region_growing", ["--segmentation", "region_growing"], 0.50),
                   ("mean_shift", ["--segmentation", "mean_shift"], 2.0),
                   ("hough", ["--segmentation", "region_growing", "--frame-lines", "hough"], 0.56))
        for seg, seg_args, thesis_time in methods:
            for _attempt in range(2):  # once more after a failure (seen: bad_alloc on a loaded machine)
                p = subprocess.run([a.features_eval, "--pairs", str(a.feature_pairs)] + seg_args,
                                   capture_output=True, text=True)
                if p.returncode == 0:
                    break
            if p.returncode != 0:
                errors.append((("table7.1", seg), p.stderr.strip()))
                continue
            row = {"method": seg, "pairs": a.feature_pairs, "thesis_time_s": thesis_time}
            for line in p.stdout.splitlines():
                m = re.search(r"([0-9.]+) ms per pair", line) if line.startswith("pairs:") else None
                if m:  # "pairs: N  (method, ..., T ms per pair)"
                    row["time_ms_per_pair"] = float(m.group(1))
                if line.startswith("all "):
                    f = line.split()
                    row.update({"tp": int(f[1]), "fp": int(f[2]), "fn": int(f[3]), "precision": float(f[4]),
                                "recall": float(f[5]), "median_3d_err_m": float(f[6])})
            t71.append(row)
        write_csv(os.path.join(a.out, "table7_1.csv"), t71)
    if a.stability and os.path.exists(a.stability):
        p = subprocess.run([a.stability, "--world", WORLDS[0]], capture_output=True, text=True)
        if p.returncode != 0:
            errors.append((("table7.2",), p.stderr.strip()))
        else:
            thesis72 = {"A": (76, 6, 18), "B": (94, 6, 0), "C": (85, 15, 0)}
            for r in csv.DictReader(p.stdout.splitlines()):
                n = max(1, int(r["features"]))
                th = thesis72[r["experiment"]]
                t72.append({"experiment": r["experiment"], "description": r["description"],
                            "positions": int(r["positions"]), "captures": int(r["captures"]),
                            "features": int(r["features"]),
                            "correct_pct": round(100 * int(r["correct"]) / n, 1),
                            "occlusion_pct": round(100 * int(r["occlusion"]) / n, 1),
                            "out_of_view_pct": round(100 * int(r["out_of_view"]) / n, 1),
                            "false_detections": int(r["false_detections"]),
                            "thesis_correct_pct": th[0], "thesis_occlusion_pct": th[1],
                            "thesis_out_of_view_pct": th[2]})
            write_csv(os.path.join(a.out, "table7_2.csv"), t72)

    # ---------------------------------------------------------------- plots
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        def finish_plot(name, ylabel, title, xlabel=None, legend_size=7):
            if xlabel:
                plt.xlabel(xlabel)
            plt.ylabel(ylabel)
            plt.title(title)
            plt.legend(fontsize=legend_size)
            plt.tight_layout()
            plt.savefig(os.path.join(a.out, name))
            plt.close()
        for fig, sp_list, name in (("7.1", ["1:1"], "fig7_1_masters_equal_speed.png"),
                                   ("7.2", ["1:1.5", "1:2"], "fig7_2_masters_different_speed.png")):
            plt.figure(figsize=(9, 4))
            labels = ["single"] + MASTER + BASE
            width = 0.8 / (len(WORLDS) * len(sp_list))
            i = 0
            for w in WORLDS:
                for sp in sp_list:
                    ys = [explo("single", w) if s == "single" else explo(s, w, sp) for s in labels]  # thesis mode
                    plt.bar([x + i * width for x in range(len(labels))], ys, width, label=f"{w} {sp}")
                    i += 1
            plt.xticks([x + 0.4 - width / 2 for x in range(len(labels))], labels)
            finish_plot(name, "exploration time (s)", f"Fig. {fig} analogue: master strategies")
        if t71:
            plt.figure(figsize=(6, 4))
            xs = range(len(t71))
            plt.bar([x - 0.2 for x in xs], [r.get("time_ms_per_pair", 0) / 1000 for r in t71], 0.4,
                    label="this project (s per pair)")
            plt.bar([x + 0.2 for x in xs], [r["thesis_time_s"] for r in t71], 0.4, label="thesis Table 7.1 (s)")
            plt.xticks(list(xs), [r["method"] for r in t71])
            plt.yscale("log")
            finish_plot("table7_1_time.png", "execution time (s)", "Table 7.1 analogue")
        plt.figure(figsize=(6, 4))
        for i, w in enumerate(WORLDS):
            ys = [stime("slaves", w, st, 3) for st in ("centralized", "distributed")]
            plt.bar([x + i * 0.4 for x in range(2)], ys, 0.4, label=w)
        plt.xticks([0.2, 1.2], ["centralized", "distributed"])
        finish_plot("fig7_3_slaves_three.png", "slave time (s), 3 slaves", "Fig. 7.3 analogue")
        plt.figure(figsize=(7, 4))
        for st in SLAVE:
            plt.plot(SLAVE_COUNTS, [stime("sweep", WORLDS[1], st, n) for n in SLAVE_COUNTS], marker="o", label=st)
        finish_plot("fig7_4_slaves_sweep.png", "slave time (s)", f"Fig. 7.4 analogue ({WORLDS[1]})", xlabel="slaves",
                    legend_size=None)
        plots = True
    except ImportError:
        print("eval: python3-matplotlib missing, no plots", file=sys.stderr)
        plots = False

    # ---------------------------------------------------------------- targets
    w0 = WORLDS[0]
    three = stime("slaves", w0, "distributed", 3) / stime("slaves", w0, "distributed", 1)
    wall_2m = res("subareas", w0)["wall_s"]
    cent3 = stime("slaves", w0, "centralized", 3) / stime("slaves", w0, "centralized", 1)

    def rules_note(w):
        one = stime("slaves", w, "distributed", 1)
        return (f"balanced handover (ours, default); thesis 4.3.3 idle handover only: "
                f"{stime('slaves_rule', w, 'prospect', 3) / one:.3f}; Alg. 5.3 prediction alone: "
                f"{stime('slaves_rule', w, 'none', 3) / one:.3f}; centralized (Alg. 5.2, lists stand): "
                f"{stime('slaves', w, 'centralized', 3) / stime('slaves', w, 'centralized', 1):.3f}")

    def split_bound(mode):
        """5.4.1 case 2 for a perfect split of one robot's walk between two masters from the same start:
        (T_nav / 2 + t_task (N / 2 + 1)) / (T_nav + t_task (N + 1)) = 0.5 + t_task / (2 T_1) > 0.5."""
        r = results.get(("single", w0, "1:1", mode))
        if not r or "error" in r:
            return float("nan")
        m = masters_of(r)[0]
        return (m["navigation_time_s"] / 2 + a.t_task * (m["steps"] / 2 + 1)) / r["exploration_time_s"]

    target_rows = []  # dicts: ratio, value, target, met, note
    summary = {}

    def target(name, v, lim, note=""):
        target_rows.append({"ratio": name, "value": round(v, 3), "target": lim, "met": v <= lim, "note": note})

    for mode, starts, label in (("thesis", None, "thesis prospects (E^l on), common start"),
                                ("nav", None, "E^l neutral (as the baseline), common start"),
                                ("thesis", "opposite", "thesis prospects, two entrances (5.4.3)"),
                                ("nav", "opposite", "E^l neutral, two entrances (5.4.3)")):
        best = min(MASTER, key=lambda s: explo(s, w0, mode=mode, starts=starts))
        bt = explo(best, w0, mode=mode, starts=starts)
        r1 = bt / explo("single", w0, mode=mode)
        r2 = bt / explo("nearest", w0, mode=mode, starts=starts)
        ov = res(best, w0, mode=mode, starts=starts)["overlap_ratio"]
        summary[(mode, starts)] = (best, r1, r2, ov)
        note = "" if starts else f"perfect split of the single robot's walk: {split_bound(mode):.3f}"
        target(f"[{label}] two masters ({best}) / one master, {w0}", r1, 0.5, note)
        target(f"[{label}] two masters ({best}) / uncoordinated nearest pair", r2, 0.75)
        target(f"[{label}] overlap_ratio of the coordinated pair ({best})", ov, 0.3)
    target(f"three distributed slaves / one slave, same task list, {w0}", three, 0.4, rules_note(w0))
    w1 = WORLDS[1]
    target(f"three distributed slaves / one slave, same task list, {w1} (the issue names no world)",
           stime("slaves", w1, "distributed", 3) / stime("slaves", w1, "distributed", 1), 0.4, rules_note(w1))
    target("coop_sim wall time, 60x20 two masters (s, this run, loaded machine)", wall_2m, 1.0,
           "make eval runs jobs in parallel; bench.json coop_sim_ms_60x20 is the measure")
    write_csv(os.path.join(a.out, "targets.csv"), target_rows)
    lines = []
    for t in target_rows:
        verdict = "met" if t["met"] else "NOT met"
        lines.append(f"| {t['ratio']} | {t['value']:.3f} | <= {t['target']} | {verdict} | {t['note']} |")
        print(f"target: {t['ratio']}: {t['value']:.3f} (<= {t['target']}: {verdict})")
    with open(os.path.join(a.out, "figures.json"), "w") as f:
        json.dump({"two_masters_vs_one_ratio": summary[("thesis", None)][1],
                   "two_masters_vs_nearest_ratio": summary[("thesis", None)][2],
                   "overlap_ratio": summary[("thesis", None)][3],
                   "nav_two_masters_vs_one_ratio": summary[("nav", None)][1],
                   "nav_two_masters_vs_nearest_ratio": summary[("nav", None)][2],
                   "nav_overlap_ratio": summary[("nav", None)][3],
                   "nav_perfect_split_bound": split_bound("nav"),
                   "three_slaves_vs_one_ratio": three,
                   "three_centralized_slaves_vs_one_ratio": cent3,
                   "three_slaves_prospect_handover_vs_one_ratio":
                       stime("slaves_rule", w0, "prospect", 3) / stime("slaves", w0, "distributed", 1),
                   "three_slaves_no_handover_vs_one_ratio":
                       stime("slaves_rule", w0, "none", 3) / stime("slaves", w0, "distributed", 1)}, f, indent=1)

    def sat(st):
        ys = [stime("sweep", WORLDS[1], st, n) for n in SLAVE_COUNTS]
        lo = min(ys)
        for n, y in zip(SLAVE_COUNTS, ys):
            if y <= 1.05 * lo:
                return n
        return SLAVE_COUNTS[-1]

    # ---------------------------------------------------------------- README
    md = ["# Strategy evaluation (coop_sim, thesis 7.1)", "",
          f"Generated by scripts/strategy_sim_eval.py in {time.time() - t0:.0f} s ({len(jobs)} runs, "
          f"t_task = {a.t_task} s, speed {V} m/s, sensor range 8 m, grid 0.2 m, seed 1).", "",
          "## Targets (issue 11)", "", "| ratio | value | target | | note |", "|---|---|---|---|---|"] + lines + [
          "", "## Master strategies (Fig. 7.1 / 7.2 analogues; masters.csv)", "",
          "analytic_time_s = max{t_A N_A + t_task (N_A + 1), t_B N_B + t_task (N_B + 1)} with the simulated N and "
          "mean step time per robot (5.4.1 case 2; 5.4.2/5.4.3 reduce to it with their own N). "
          "Non-cooperative time of 5.4.2 (max{t_A,t_B} N_total + t_task (N_total + 1), one robot's N_total): " +
          ", ".join(f"{w}: {v:.0f} s" for w, v in noncoop.items()) + ".", "",
          ] + md_table(sorted(rows, key=lambda r: (r["world"], r["prospect"], r["starts"], r["speeds"], r["strategy"])))
    lrows = []
    for loss in (0.0, 0.1, 0.3):
        r = results.get(("loss", loss), {})
        if "error" in r or not r:
            continue
        pr = r["protocol"]
        lrows.append({"loss": loss, "exploration_time_s": round(r["exploration_time_s"], 1),
                      "overlap_ratio": round(r["overlap_ratio"], 3), "messages": pr["messages_sent"],
                      "delivered": pr["messages_delivered"], "failed": pr["messages_failed"],
                      "packets": pr["packets"], "packets_lost": pr["packets_lost"],
                      "latency_mean_ms": round(1000 * pr["latency_mean_s"], 1),
                      "latency_max_ms": round(1000 * pr["latency_max_s"], 1)})
    if lrows:
        md += ["", f"## Communication through the protocol core ({WORLDS[0]}, sub-areas, thesis prospects)", "",
               "Acknowledgements with the strategy events (POSITION ID 1), actual positions (ID 0) and the edge map "
               "of every scan (MAP ID 0) go through the responders and endpoints of 5.2.2 over a simulated network "
               "(20 ms per packet); lost packets are retransmitted by the protocol.", ""] + md_table(lrows)
    md += ["", "## Slaves (Fig. 7.3 / 7.4 analogues; slaves.csv)", ""] + md_table(srows)
    md += ["", "Saturation (first slave count within 5 % of the best time, " + WORLDS[1] + "): " +
           ", ".join(f"{st}: {sat(st)}" for st in SLAVE) + " (thesis: 9 and 6 slaves in its two buildings).", ""]
    # what matches the thesis
    claims = []
    for w in WORLDS:
        half = all(explo(s, w) <= 0.5 * explo("single", w) for s in MASTER)
        claims.append(f"- {w}: every two-master strategy <= half of one robot (7.1.1): {'yes' if half else 'no'} "
                      f"(single {explo('single', w):.0f} s; " +
                      ", ".join(f"{s} {explo(s, w):.0f} s" for s in MASTER) + ").")
        eq_best = min(MASTER, key=lambda s: explo(s, w))
        claims.append(f"- {w}: best at equal speed: {eq_best} (thesis: dynamic).")
        for sp in ("1:1.5", "1:2"):
            b = min(MASTER, key=lambda s: explo(s, w, sp))
            claims.append(f"- {w}: best at speeds {sp}: {b} (thesis: sub-areas).")
        c3, d3 = stime("slaves", w, "centralized", 3), stime("slaves", w, "distributed", 3)
        claims.append(f"- {w}: three slaves distributed {d3:.0f} s vs centralized {c3:.0f} s "
                      f"(ratio {d3 / c3:.2f}; thesis: distributed close to centralized).")
    for st in ("centralized", "distributed"):
        v1 = [stime("sweep", WORLDS[1], st + "_v1", n) for n in SLAVE_COUNTS]
        v0 = [stime("sweep", WORLDS[1], st, n) for n in SLAVE_COUNTS]
        worse = sum(1 for x, y in zip(v1, v0) if x > y)
        claims.append(f"- {st}_v1 slower than {st} in {worse} of {len(SLAVE_COUNTS)} team sizes (thesis: the weak "
                      f"coordination is the worst).")
    if t71:
        md += ["## Table 7.1 analogue (features_eval, table7_1.csv)", "",
               f"Execution time of the feature extraction per stereo pair (640x480, this machine, one OpenCV thread) "
               f"and detection quality on {a.feature_pairs} simulated pairs, beside the thesis' times (Pentium III "
               "1 GHz). The thesis' third method, ISSA (Hough transform, Rous), is not implemented; 'hough' is region "
               "growing with Hough-transform border lines (features_eval --frame-lines hough) in its place.", ""] + \
            md_table(t71)
        by = {r["method"]: r.get("time_ms_per_pair") for r in t71}
        if by.get("region_growing") and by.get("mean_shift"):
            md += ["", f"Mean shift / region growing time ratio: "
                       f"{by['mean_shift'] / by['region_growing']:.1f} (thesis: 2.0 / 0.50 = 4).", ""]
    if t72:
        md += ["## Table 7.2 analogue (coop_feature_stability, table7_2.csv)", "",
               f"Region-growing extractor on {WORLDS[0]}: every feature that some capture position sees within 8 m "
               "by line of sight counts once; correct = detected and classified in some capture, occlusion = in an "
               "image but never extracted, out of view = never in a camera's field of view. A: the single master's "
               "exploration path, a front view every 5 m; B: 4 m in front of every feature, facing it; C: the "
               "exploration's stops with a 4-view sweep. Thesis values beside.", ""] + md_table(t72) + [""]
    md += ["## Against the thesis", ""] + claims + [
        "", "Notes. The simulator runs the exploration library's strategies; sub-areas use the automatic layout "
        "(--subarea-rows 0: near-square cells, 2 rows on the 60 x 20 m ring) because a strip across the ring holds "
        "both of its corridors. Prospect modes: 'thesis' uses E^l from the features found so far; with "
        "no_feature_cost 10 against a normalised E^d in [0, 1], E^l dominates eq. 4.5, so a single robot skips "
        f"featureless frontiers (rooms) and comes back for them later ({explo('single', w0):.0f} s vs "
        f"{explo('single', w0, mode='nav'):.0f} s with E^l neutral on the computer centre); the coordinated pairs "
        "lose less to it because E^cor / the sub-areas keep each robot on its own part. 'nav' (E^l neutral) compares "
        "against the nearest-frontier baseline with the same information. With a common start the best pair cannot "
        "reach 0.5 of one robot in 'nav' mode: even a perfect split of the single robot's walk costs "
        "(T_nav/2 + t_task (N/2 + 1)) / (T_nav + t_task (N + 1)) = 0.5 + t_task / (2 T_1) = "
        f"{split_bound('nav'):.3f} (5.4.1 case 2, the extraction at the common start is paid by both); from two "
        "entrances it is reached. The baselines are not part of the thesis. Slaves start together after the "
        "exploration (all tasks known) with one master's task list (nav mode; one task per door / extinguisher "
        "found, 1 m in front of it), scan 30 s per task, 0.2 m/s (Table 7.3). Each slave runs the allocation "
        "library's negotiator as slave_agent does: distributed = the Alg. 5.3 prediction plus the negotiator's "
        "default balanced handover (ours, beyond the thesis: right after the prediction the slaves move tasks from "
        "the slave with the latest estimated finish, travel + scan along its route, to where they lower it, by "
        "HANDOVER messages; later, once a second, the slave with the largest estimated remaining time hands an idle "
        "peer the part of its route that lowers the later finish), centralized = the Alg. 5.2 lists, which stand; "
        "routes are re-ordered at every place. Both algorithms split by task count (ThresholdTask), so on the ring "
        "the slave sent to the far side carries the longest walk; 'handover prospect' rows are the thesis' 4.3.3 "
        "idle handover alone (the busiest slave gives an idle peer one task by prospect values), 'handover none' "
        "the Alg. 5.3 prediction alone. The centralized lists get no handover (as in slave_agent), so the "
        "distributed / centralized comparison includes our extension.", ""]
    if plots:
        md += ["Plots: fig7_1_masters_equal_speed.png, fig7_2_masters_different_speed.png, fig7_3_slaves_three.png, "
               "fig7_4_slaves_sweep.png; partitions: partition_<strategy>.png.", ""]
    if errors:
        md += ["Failed runs: " + "; ".join(f"{k}: {e}" for k, e in errors), ""]
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(md))
    print(f"eval: wrote {a.out}/README.md, masters.csv, slaves.csv ({time.time() - t0:.0f} s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
