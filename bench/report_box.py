"""The turbulence-box rows of bench/report.py (docs/performance.md, "Turbulence boxes").

Inputs in RUN_DIR: box.json (bench_box: BM_Box31x31Bts, BM_Box31x31Generate, BM_BoxFftOnly31x31),
box_cli.json (the `windlog box` run under /usr/bin/time -v: wall time and peak RSS),
turbsim_box.json (TurbSim on the same case, only when TURBSIM pointed at a binary) and
baseline_box_veers.json (the numpy Veers baseline). Without a TurbSim run, the figure measured on
a machine of this kind is quoted instead (QUOTED_TURBSIM_*), and the row says so.
"""

# TurbSim v5, single precision, OpenBLAS, one thread, on a 2-core machine of this kind: the
# 31 x 31, 5 m, 630 s at 0.05 s, IEC Kaimal class B case.
QUOTED_TURBSIM_S = 113.0
QUOTED_TURBSIM_RSS_MB = 302264 / 1024  # MiB
TARGET_SPEEDUP = 20.0


def box(run_dir, table, res, load, gb_median, status):
    doc = load(run_dir, "box.json")
    full = gb_median(doc, "BM_Box31x31Bts/real_time")
    gen = gb_median(doc, "BM_Box31x31Generate/real_time")
    fft = gb_median(doc, "BM_BoxFftOnly31x31/real_time")
    cli = load(run_dir, "box_cli.json") or {}
    ts = load(run_dir, "turbsim_box.json")
    veers = load(run_dir, "baseline_box_veers.json")
    if not full:
        table.add("box", "31x31 x 12600 box with .bts", "not run")
        return
    out = {"box_bts_cpu_s": full["cpu_s"], "box_bts_real_s": full["real_s"]}
    if ts:
        ref_s, ref_rss, ref_src = ts["user_s"] + ts["sys_s"], ts["max_rss_kb"] / 1024, "measured"
        out.update({"turbsim": ts})
    else:
        ref_s, ref_rss, ref_src = QUOTED_TURBSIM_S, QUOTED_TURBSIM_RSS_MB, "quoted"
    speedup = ref_s / full["cpu_s"]
    out.update({"turbsim_s": ref_s, "turbsim_source": ref_src, "speedup_vs_turbsim": speedup,
                "target_turbsim_met": speedup >= TARGET_SPEEDUP})
    table.add("box", "31x31 x 12600 IEC box incl. .bts, 1 thread", f"{full['cpu_s']:.2f} s",
              f"TurbSim {ref_s:.1f} s ({ref_src})", f">= {TARGET_SPEEDUP:.0f}x",
              f"{speedup:.0f}x " + status(speedup >= TARGET_SPEEDUP))
    if gen:
        out["box_generate_cpu_s"] = gen["cpu_s"]
        table.add("box", "  of which generate_box()", f"{gen['cpu_s']:.2f} s")
    if fft:
        out.update({"box_fft_only_cpu_s": fft["cpu_s"],
                    "box_ratio_to_fft_only": full["cpu_s"] / fft["cpu_s"]})
        table.add("box", "  FFT-only limit (same transforms)", f"{fft['cpu_s']:.2f} s", "",
                  "", f"box {full['cpu_s'] / fft['cpu_s']:.1f}x the limit")
    if cli.get("max_rss_kb"):
        rss = cli["max_rss_kb"] / 1024
        out.update({"box_cli_wall_s": cli.get("wall_s"), "box_cli_rss_mb": rss})
        table.add("box", "  windlog box peak RSS", f"{rss:.0f} MiB",
                  f"TurbSim {ref_rss:.0f} MiB ({ref_src})")
    if veers:
        out["veers"] = {k: veers.get(k) for k in ("exponent", "extrapolated_31x31_s",
                                                   "extrapolated_31x31_s_per_freq", "grids",
                                                   "measured_31x31", "dtype", "cholesky")}
        per = ", ".join(f"{g['grid']} {g['cpu_s_per_freq'] * 1e6:.0f} us"
                        for g in veers.get("grids", []))
        table.add("box", "Veers numpy, per frequency", per, "", "",
                  f"~N^{veers['exponent']:.2f}")
        table.add("box", "Veers numpy, 31x31 box (extrapolated)",
                  f"{veers['extrapolated_31x31_s']:.0f} s", f"ours {full['cpu_s']:.2f} s", "",
                  f"{veers['extrapolated_31x31_s'] / full['cpu_s']:.0f}x")
        m = veers.get("measured_31x31")
        if m:
            table.add("box", "Veers numpy, 31x31 box (31x31 bins timed)", f"{m['box_s']:.0f} s",
                      f"ours {full['cpu_s']:.2f} s", "", f"{m['box_s'] / full['cpu_s']:.0f}x")
    res["box"] = out
