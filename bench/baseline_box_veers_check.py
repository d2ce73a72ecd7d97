"""`bench/baseline_box_veers.py --check`: the baseline checks its own output.

On a 5 x 5 grid at nt 4096, pooled over --check-boxes boxes, for every dtype x Cholesky routine
it would use: sigma of u, v and w within 10 % of the model's band variance, the u co-coherence of
neighbours (y and z) in 0.05-0.2 Hz within 0.05 of the model's, and the hub's mean within 5 % of
U_hub. Prints PASS or FAIL; the benchmark's figures mean something only if this passes.
"""

import math
import sys

import numpy as np
import scipy.fft


def check(args, bv):
    """The baseline's own output on 5x5, nt 4096, pooled over args.check_boxes boxes."""
    n, nt = 5, 4096
    dtypes = ("float32", "float64") if args.dtype == "auto" else (args.dtype,)
    choleskys = ("lapack", "numpy") if args.cholesky == "auto" else (args.cholesky,)
    rng = np.random.default_rng(2)
    res = {"tool": "baseline_box_veers.py --check", "grid": f"{n}x{n}", "nt": nt,
           "boxes": args.check_boxes, "band_hz": list(bv.CHECK_BAND_HZ),
           "separation_m": bv.SPACING_M, "results": {}}
    passed = True
    for dtype, chol in [(d, c) for d in dtypes for c in choleskys]:
        box = bv.Box(n, nt, dtype, chol)
        band = (box.freq >= bv.CHECK_BAND_HZ[0]) & (box.freq <= bv.CHECK_BAND_HZ[1])
        var = np.zeros(3)
        cross, pa, pb = 0.0, 0.0, 0.0
        means = []
        for _ in range(args.check_boxes):
            series = box.make(rng)
            means.append(float(np.mean(series[0][box.points // 2])))
            for c in range(3):
                var[c] += float(np.mean(np.var(series[c], axis=1)))
            x = scipy.fft.rfft(series[0] - series[0].mean(axis=1, keepdims=True), axis=1,
                               workers=1)[:, band].reshape(n, n, -1)  # [iz, iy, bin]
            for a, b in ((x[:, :-1], x[:, 1:]), (x[:-1, :], x[1:, :])):  # y and z neighbours
                cross += float(np.sum(a * np.conj(b)).real)
                pa += float(np.sum(np.abs(a) ** 2))
                pb += float(np.sum(np.abs(b) ** 2))
        sigma = np.sqrt(var / args.check_boxes)
        model = np.array([math.sqrt(float(np.sum(box.amp[c][1]))) for c in range(3)])
        coh_sample = cross / math.sqrt(pa * pb)
        s_band = box.amp[0][1][band]
        coh = np.exp(-bv.COH_A * np.sqrt((box.freq[band] * bv.SPACING_M / bv.U_HUB_MS) ** 2 +
                                      (bv.COH_B * bv.SPACING_M) ** 2))
        coh_model = float(np.sum(s_band * coh) / np.sum(s_band))
        ratio = sigma / model
        ok_sigma = bool(np.all(np.abs(ratio - 1.0) <= 0.10))
        ok_coh = abs(coh_sample - coh_model) <= 0.05
        ok_mean = abs(float(np.mean(means)) - bv.U_HUB_MS) <= 0.05 * bv.U_HUB_MS
        ok = ok_sigma and ok_coh and ok_mean
        passed = passed and ok
        res["results"][f"{dtype}/{chol}"] = {
            "sigma_ms": sigma.tolist(), "sigma_model_band_ms": model.tolist(),
            "sigma_ratio": ratio.tolist(), "u_coherence_sample": coh_sample,
            "u_coherence_model": coh_model, "hub_mean_ms": float(np.mean(means)),
            "pass": ok}
        bv.log(f"check {dtype} {chol}: sigma u/v/w "
            f"{sigma[0]:.3f}/{sigma[1]:.3f}/{sigma[2]:.3f} m/s vs "
            f"model over band {model[0]:.3f}/{model[1]:.3f}/{model[2]:.3f} (ratios "
            f"{ratio[0]:.3f}/{ratio[1]:.3f}/{ratio[2]:.3f}, within 10 %: {ok_sigma}); u "
            f"co-coherence at {bv.SPACING_M:g} m in {bv.CHECK_BAND_HZ[0]}-{bv.CHECK_BAND_HZ[1]} Hz "
            f"{coh_sample:.3f} vs model {coh_model:.3f} (within 0.05: {ok_coh}); hub mean "
            f"{np.mean(means):.3f} m/s: {'PASS' if ok else 'FAIL'}")
    res["pass"] = passed
    print("PASS" if passed else "FAIL", file=sys.stderr)
    return res, passed
