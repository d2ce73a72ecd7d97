#!/usr/bin/python3
"""Assemble one scripts/bench run into one table and bench/results.json.

Usage: report.py RUN_DIR OUT_JSON. RUN_DIR holds what scripts/bench wrote: Google Benchmark JSON
(refit1024.json, refit_windows.json, field.json, box.json, store.json), the baselines' JSON
(baseline_refit.json, baseline_refit_2point.json, baseline_field.json, baseline_veers.json),
fftwf_wisdom.txt (the FFTW plans bench_field ran with), loadgen.json and machine.json. Missing
parts are reported as "not run" rather than failing the whole report.

Ratios use CPU time (user + system of the benchmarked thread or process): the machine is shared,
and CPU time is the part of wall time that does not depend on what else is running. Both are
recorded in the JSON.
"""

import json
import math
import os
import sys

import report_box


def load(run_dir, name):
    path = os.path.join(run_dir, name)
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


# Two median misfits this close are "equal": both solvers stop at a relative cost change of 1e-10,
# so differences below this are where each one stopped, not a better or worse optimum.
MISFIT_EQUAL_DEX = 5e-4

UNIT_S = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def gb_median(doc, run_name):
    """The median aggregate of one Google Benchmark run (times in seconds), or None. With a
    single repetition Google Benchmark writes no aggregates: the one run is used instead."""
    if not doc:
        return None
    runs = [b for b in doc.get("benchmarks", []) if b.get("run_name") == run_name]
    pick = next((b for b in runs if b.get("aggregate_name") == "median"), None)
    if pick is None:
        pick = next((b for b in runs if b.get("run_type") == "iteration"), None)
    if pick is None:
        return None
    scale = UNIT_S[pick.get("time_unit", "ns")]
    out = dict(pick)
    out["real_s"], out["cpu_s"] = pick["real_time"] * scale, pick["cpu_time"] * scale
    return out


def median(xs):
    xs = sorted(x for x in xs if x is not None)
    if not xs:
        return None
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


class Table:
    def __init__(self):
        self.rows = []

    def add(self, section, metric, value, reference="", target="", status=""):
        self.rows.append((section, metric, value, reference, target, status))

    def text(self):
        head = ("area", "metric", "measured", "reference", "target", "")
        widths = [max(len(str(r[i])) for r in self.rows + [head]) for i in range(6)]
        line = "  ".join("-" * w for w in widths)
        fmt = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()
        return "\n".join([fmt(head), line] + [fmt(r) for r in self.rows])


def status(ok):
    return "" if ok is None else ("MET" if ok else "MISSED")


def ms(s):
    return "n/a" if s is None else f"{s * 1e3:.3f} ms"


def refit(run_dir, table, res):
    cpp = load(run_dir, "refit_windows.json")
    py = load(run_dir, "baseline_refit.json")
    py2 = load(run_dir, "baseline_refit_2point.json")
    doc = load(run_dir, "refit1024.json")
    one = gb_median(doc, "BM_Refit1024/prior:0")
    with_prior = gb_median(doc, "BM_Refit1024/prior:1")
    out = {"cases": []}
    if one:
        out["BM_Refit1024_cpu_s"], out["BM_Refit1024_real_s"] = one["cpu_s"], one["real_s"]
        table.add("refit", "BM_Refit1024 (h1, 3 cases in turn)", ms(one["cpu_s"]) + " cpu",
                  ms(one["real_s"]) + " wall")
    if one and with_prior:
        # The same windows with the default prior, in the same run (target: at most 1.2x).
        ratio = with_prior["cpu_s"] / one["cpu_s"]
        out["BM_Refit1024_prior_cpu_s"] = with_prior["cpu_s"]
        out["prior_over_free"] = ratio
        table.add("refit", "BM_Refit1024 with the default prior", ms(with_prior["cpu_s"]) + " cpu",
                  f"{ratio:.2f}x the free fit", "<= 1.2x", status(ratio <= 1.2))
    if not cpp or not py:
        table.add("refit", "20 shared windows x 3 cases", "not run")
        res["refit"] = out
        return
    py_cases = {c["name"]: c for c in py["cases"]}
    py2_cases = {c["name"]: c for c in py2["cases"]} if py2 else {}
    speedups, misfit_ok = [], []
    for i in range(3):
        b = gb_median(cpp, f"BM_RefitPaperWindows/{i}")
        if not b:
            continue
        name = b.get("label", f"case{i + 1}")
        p = py_cases.get(name)
        if not p:
            continue
        n = b["windows"]
        c_cpu, c_wall = b["cpu_s"] / n, b["real_s"] / n
        speedup = p["cpu_s_per_fit"] / c_cpu
        speedups.append(speedup)
        ok = b["median_logrms_fit_dex"] <= p["median_logrms_fit_dex"] + MISFIT_EQUAL_DEX
        misfit_ok.append(ok)
        row = {"name": name, "windows": n, "cpp_cpu_s_per_fit": c_cpu, "cpp_wall_s_per_fit": c_wall,
               "scipy_cpu_s_per_fit": p["cpu_s_per_fit"], "scipy_wall_s_per_fit": p["wall_s_per_fit"],
               "speedup_cpu": speedup, "speedup_wall": p["wall_s_per_fit"] / c_wall,
               "cpp_converged": b["converged"], "scipy_converged": p["converged"]}
        for key in ("median_logrms_fit_dex", "median_logrms_truth_dex",
                    "median_logrms_kaimal_dex"):
            row["cpp_" + key], row["scipy_" + key] = b[key], p[key]
        if name in py2_cases:
            row["scipy_2point_cpu_s_per_fit"] = py2_cases[name]["cpu_s_per_fit"]
            row["speedup_cpu_vs_2point"] = py2_cases[name]["cpu_s_per_fit"] / c_cpu
        out["cases"].append(row)
        table.add("refit", f"{name}: time per fit, C++ vs scipy", ms(c_cpu) + " cpu",
                  ms(p["cpu_s_per_fit"]) + " cpu", ">= 100x", f"{speedup:.1f}x")
        table.add("refit", f"{name}: median log-RMS misfit (data)",
                  f"{b['median_logrms_fit_dex']:.4f} dex",
                  f"{p['median_logrms_fit_dex']:.4f} dex", "<= scipy (+0.0005)", status(ok))
        table.add("refit", f"{name}: median log-RMS vs true S(n)",
                  f"{b['median_logrms_truth_dex']:.4f} dex",
                  f"{p['median_logrms_truth_dex']:.4f} dex")
    if speedups:
        out["speedup_cpu_median"] = median(speedups)
        out["target_speedup_met"] = min(speedups) >= 100
        out["target_misfit_met"] = all(misfit_ok)
        table.add("refit", "speed-up (median of cases)", f"{median(speedups):.1f}x", "",
                  ">= 100x", status(min(speedups) >= 100))
    res["refit"] = out


def field(run_dir, table, res):
    doc = load(run_dir, "field.json")
    f = gb_median(doc, "BM_Field64x8192")
    t = gb_median(doc, "BM_FftwOnly64x8192")
    coh = gb_median(doc, "BM_CoherentField64x8192")
    coh_new = gb_median(doc, "BM_CoherentField64x8192NewModel")
    py = load(run_dir, "baseline_field.json")
    veers = load(run_dir, "baseline_veers.json")
    out = {}
    try:
        with open(os.path.join(run_dir, "fftwf_wisdom.txt"), encoding="utf-8") as fh:
            out["fftw_wisdom"] = fh.read().splitlines()
    except OSError:
        pass
    if not f:
        table.add("field", "BM_Field64x8192", "not run")
        res["field"] = out
        return
    out.update({"field_cpu_s": f["cpu_s"], "field_real_s": f["real_s"]})
    table.add("field", "BM_Field64x8192 (u+v, 64 x 8192)", ms(f["cpu_s"]) + " cpu",
              ms(f["real_s"]) + " wall")
    if t:
        # With the shared wisdom file both sides ran the recorded plans (bench/bench_field.cpp),
        # so the reference no longer depends on what FFTW_MEASURE chose in this process.
        r = f["cpu_s"] / t["cpu_s"]
        one_plan = "fftw_wisdom" in out
        out.update({"fftw_only_cpu_s": t["cpu_s"], "fftw_only_real_s": t["real_s"],
                    "ratio_to_fftw": r, "target_fftw_met": r <= 1.5, "shared_wisdom": one_plan})
        table.add("field", "field / FFTW transform-only" + (" (shared plan)" if one_plan else ""),
                  ms(f["cpu_s"]), ms(t["cpu_s"]), "<= 1.5x", f"{r:.2f}x {status(r <= 1.5)}")
    if py:
        s = py["cpu_s_per_field"] / f["cpu_s"]
        out.update({"numpy_cpu_s": py["cpu_s_per_field"], "numpy_wall_s": py["wall_s_per_field"],
                    "speedup_vs_numpy": s, "target_numpy_met": s >= 10})
        table.add("field", "numpy / field (speed-up)", ms(f["cpu_s"]),
                  ms(py["cpu_s_per_field"]) + " numpy", ">= 10x", f"{s:.1f}x {status(s >= 10)}")
    if not coh:
        table.add("field", "BM_CoherentField64x8192", "not run")
        res["field"] = out
        return
    rc = coh["cpu_s"] / f["cpu_s"]
    out.update({"coherent_cpu_s": coh["cpu_s"], "coherent_real_s": coh["real_s"],
                "coherent_ratio_to_field": rc, "target_coherent_met": rc <= 2.5})
    table.add("field", "BM_CoherentField64x8192 (Davenport, 0.5 m)", ms(coh["cpu_s"]) + " cpu",
              ms(coh["real_s"]) + " wall")
    table.add("field", "coherent / independent-point field", ms(coh["cpu_s"]), ms(f["cpu_s"]),
              "<= 2.5x", f"{rc:.2f}x {status(rc <= 2.5)}")
    if coh_new:
        out.update({"coherent_new_model_cpu_s": coh_new["cpu_s"]})
        table.add("field", "  the same, a new model every field (tables rebuilt)",
                  ms(coh_new["cpu_s"]) + " cpu", ms(coh_new["real_s"]) + " wall")
    if veers:
        # Like with like: Veers refactors its matrices every field, so it is compared with our
        # field that rebuilds its eigenvalue tables every field; with both cached, the factors
        # against the tables, in the row below (no target: that is the transforms alone).
        ours = coh_new or coh
        v = veers["cpu_s_per_field"] / ours["cpu_s"]
        out.update({"veers_cpu_s": veers["cpu_s_per_field"],
                    "veers_wall_s": veers["wall_s_per_field"],
                    "veers_factor_cpu_s": veers.get("factor_cpu_s_per_field"),
                    "veers_jitter_used": veers.get("jitter_used"),
                    "veers_u_coherence_sample": veers.get("u_coherence_sample"),
                    "veers_u_coherence_model": veers.get("u_coherence_model"),
                    "speedup_vs_veers": v, "target_veers_met": v >= 50})
        table.add("field", "Veers (numpy, Cholesky per bin) / coherent, both per field",
                  ms(ours["cpu_s"]), ms(veers["cpu_s_per_field"]) + " numpy", ">= 50x",
                  f"{v:.1f}x {status(v >= 50)}")
        if veers.get("u_coherence_sample") is not None:
            band = veers.get("coherence_band_hz", ["?", "?"])
            table.add("field", f"Veers u coherence, 0.5 m, {band[0]}-{band[1]} Hz",
                      f"{veers['u_coherence_sample']:.3f} sample",
                      f"{veers['u_coherence_model']:.3f} model")
        cached = veers.get("cached_factor_cpu_s_per_field")
        if cached:
            out.update({"veers_cached_factor_cpu_s": cached,
                        "speedup_vs_veers_cached_factor": cached / coh["cpu_s"]})
            table.add("field", "Veers, factors cached / coherent, tables cached", ms(coh["cpu_s"]),
                      ms(cached) + " numpy", "", f"{cached / coh['cpu_s']:.1f}x")
    res["field"] = out


def store(run_dir, table, res):
    doc = load(run_dir, "store.json")
    imp = gb_median(doc, "BM_ImportCsv1M/iterations:1/real_time")
    app = gb_median(doc, "BM_BulkAppend1M/iterations:1/real_time")
    exp = gb_median(doc, "BM_ExportOneDay/real_time")
    out = {}
    if imp:
        rate = 1e6 / imp["real_s"]
        rate_cpu = 1e6 / imp["cpu_s"]
        out.update({"import_samples_per_s": rate, "import_samples_per_cpu_s": rate_cpu,
                    "target_import_met": rate >= 1e6})
        table.add("store", "import 1 M-row CSV (wall / cpu)", f"{rate / 1e6:.2f} M/s",
                  f"{rate_cpu / 1e6:.2f} M/s cpu", ">= 1 M/s", status(rate >= 1e6))
    if app:
        out["bulk_append_samples_per_s"] = 1e6 / app["real_s"]
        out["bulk_append_samples_per_cpu_s"] = 1e6 / app["cpu_s"]
        table.add("store", "bulk append only (no CSV parse)", f"{1e6 / app['real_s'] / 1e6:.2f} M/s",
                  f"{1e6 / app['cpu_s'] / 1e6:.2f} M/s cpu")
    if exp:
        out.update({"export_day_s": exp["real_s"], "export_day_cpu_s": exp["cpu_s"],
                    "db_samples": exp["db_samples"], "db_bytes": exp["db_bytes"],
                    "db_bytes_per_million_samples": exp["db_bytes_per_million_samples"],
                    "target_export_met": exp["real_s"] < 0.05})
        table.add("store", "one-day export from 31.5 M samples", ms(exp["real_s"]),
                  ms(exp["cpu_s"]) + " cpu", "< 50 ms", status(exp["real_s"] < 0.05))
        table.add("store", "database size per million samples",
                  f"{exp['db_bytes_per_million_samples'] / 2**20:.1f} MiB",
                  f"{exp['db_bytes'] / 2**30:.2f} GiB / year")
    if not out:
        table.add("store", "store benchmarks", "not run")
    res["store"] = out


def stream(run_dir, table, res, name="loadgen.json", section="stream", footprint=True,
           target_k=200, cpu_cores=0.5):
    """One load-generator run: `stream` with f32 frames, `stream-f16` with f16 frames (target:
    K = 500 under one core), and `stream-rt`, f32 again with the daemon's event-loop thread and
    the load generator at SCHED_FIFO 20 (scripts/bench), which keeps the other sessions' compile
    jobs on this shared machine off the two processes being measured."""
    lg = load(run_dir, name)
    if not lg:
        table.add(section, "load test", "not run")
        res[section.replace("-", "_")] = None
        return
    res[section.replace("-", "_")] = lg
    for p in lg.get("phases", []):
        k = p["clients"]
        held = p["fps_client_min"] >= 59.0 and p["latency_p99_ms"] < 5.0
        cpu = p.get("daemon_cpu_cores")
        table.add(section, f"K={k}: fps per client min / median / total",
                  f"{p['fps_client_min']:.1f} / {p['fps_client_median']:.1f} / "
                  f"{p['fps_total']:.0f}", "", "60 fps")
        table.add(section, f"K={k}: latency p50 / p99",
                  f"{p['latency_p50_ms']:.2f} / {p['latency_p99_ms']:.2f} ms", "",
                  "p99 < 5 ms" if k == target_k else "", status(held) if k == target_k else "")
        table.add(section, f"K={k}: dropped (seq gaps / reported)",
                  f"{p['seq_gap_frames']} / {p['dropped_reported']}")
        if cpu is not None:
            ok = cpu < cpu_cores if k == target_k else None
            table.add(section, f"K={k}: daemon CPU, RSS",
                      f"{cpu:.3f} cores, {p['daemon_rss_mib']:.1f} MiB",
                      f"waited {p.get('daemon_runqueue_wait_cores', float('nan')):.3f} cores "
                      f"for a CPU; loadgen {p['loadgen_cpu_cores']:.3f} cores",
                      f"< {cpu_cores:g} core" if k == target_k else "", status(ok))
    held = [p["clients"] for p in lg.get("phases", [])
            if p["fps_client_min"] >= 59.0 and p["latency_p99_ms"] < 5.0 and
            p.get("daemon_cpu_cores", 0) < cpu_cores]
    table.add(section, f"largest K holding 60 fps, p99 < 5 ms, < {cpu_cores:g} core",
              str(max(held)) if held else "none", "", str(target_k), status(target_k in held))
    st = lg.get("slow_test")
    if st:
        change = st["others_p99_change_pct"]
        table.add(section, f"slow reader, K={st['clients']}: others' p99 change",
                  f"{change:+.1f} %",
                  f"baseline spread {st['baseline_p99_spread_pct']:.1f} %; slow client lost "
                  f"{st['with_slow_reader']['slow_seq_gap_frames']} frames",
                  "<= 10 %", status(change <= 10))
    idle = lg.get("daemon_idle_rss_mib")
    if not footprint:
        return
    if idle is not None:
        table.add("footprint", "daemon RSS idle", f"{idle:.1f} MiB", "", "< 20 MB",
                  status(idle * 2**20 < 20e6))
    for p in lg.get("phases", []):
        if p["clients"] == 100 and "daemon_rss_mib" in p:
            table.add("footprint", "daemon RSS with 100 subscribers",
                      f"{p['daemon_rss_mib']:.1f} MiB", f"peak {p['daemon_hwm_mib']:.1f} MiB")


KEPT_SECTIONS = ("mqtt",)


def main():
    run_dir, out_path = sys.argv[1], sys.argv[2]
    res = {"machine": load(run_dir, "machine.json")}
    table = Table()
    refit(run_dir, table, res)
    field(run_dir, table, res)
    report_box.box(run_dir, table, res, load, gb_median, status)
    store(run_dir, table, res)
    stream(run_dir, table, res)
    stream(run_dir, table, res, "loadgen_f16.json", "stream-f16", footprint=False, target_k=500,
           cpu_cores=1.0)
    stream(run_dir, table, res, "loadgen_rt.json", "stream-rt", footprint=False)
    text = table.text()
    res["table"] = text.splitlines()
    # Other scripts' sections (scripts/bench-mqtt writes "mqtt") are kept as they were.
    try:
        with open(out_path, encoding="utf-8") as fh:
            before = json.load(fh)
    except (OSError, ValueError):
        before = {}
    for key, value in before.items():
        if key not in res and key in KEPT_SECTIONS:
            res[key] = value
    with open(out_path, "w", encoding="utf-8") as fh:
        json.dump(res, fh, indent=1, default=str)
        fh.write("\n")
    m = res["machine"] or {}
    print(f"windlogd benchmarks ({m.get('date_utc', '?')}, {m.get('cpu_model', '?')}, "
          f"{m.get('cpus', '?')} CPUs, load {m.get('loadavg_start', '?')} -> "
          f"{m.get('loadavg_end', '?')})")
    print(text)


if __name__ == "__main__":
    main()
