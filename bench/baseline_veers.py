#!/usr/bin/python3
"""numpy baseline of one coherent wind field by the Veers (1988) method, as TurbSim makes it.

Run with /usr/bin/python3. The same field as BM_CoherentField64x8192: u (Olesen, paper case 1,
scaled to sigma_u = 1.1 m/s over the field's band, mean 3.81 m/s) and v (Kaimal lateral) at 64
points 0.5 m apart x 8192 samples at 60 Hz, with Davenport coherence exp(-C n d / U), C_u = 10,
C_v = 6.5, U = 3.81 m/s. Per frequency bin k = 1 .. N/2 and component, the Veers method builds
the 64 x 64 cross-spectral matrix S_k df C_k (C_k,ij = coh(|y_i - y_j|, n_k)), factors it by
Cholesky, H_k H_k^T = S_k df C_k, and colours complex white noise with H_k; one inverse real FFT
per point then gives the series. Nothing is kept between fields: each field builds and factors
its 2 x 4096 matrices again, as every TurbSim run does (that is the method's cost, and the point
of the comparison). The bin amplitudes are bench/baseline_field.py's, so the variance per bin is
identical to the independent-point baseline's.

This is the fastest honest numpy version found on this machine:
- The coherence matrices are Toeplitz (a regular line), so 64 exp() per bin fill each matrix
  through a strided view instead of 4096 (8x faster than exp over the stack; same values).
- All 4096 Cholesky factorisations of a component are one np.linalg.cholesky call on the
  (N/2, M, M) stack (LAPACK potrf per matrix in C, no Python loop). A Python loop over
  scipy.linalg.cholesky measured the same here. --dtype float32 (the default; single precision
  like the C++ synthesis, and the matrices' condition number of at most ~1e4 leaves float32
  factors accurate to ~1e-3) or float64: potrf took the same time in both and the colouring is
  faster in float32, so float32 is the faster of the two (~8 % here).
- The PSD is the same at every point, so chol(S_k df C_k) = sqrt(S_k df) chol(C_k): the
  coherence matrix is factored and the bin amplitude applied to the coloured noise (exact).
- The colouring is one batched matmul (N/2 stacked 64 x 64 times 64 x 2: re and im together),
  the transform scipy.fft.irfft on complex64 with workers=1 over all points.
--cached-factor additionally times the same field with the factors computed once and reused (only
normals, colouring and transforms per field): the fair counterpart of a generator that caches
its tables, as the C++ one does; it is reported beside the main figure, not instead of it.

Singular matrices: exp(-a |i - j|) is a Kac-Murdock-Szego matrix, positive definite for every
a > 0 (its inverse is tridiagonal), so even the lowest bin, where coherence is near 1 over the
whole line, has a condition number of only ~1e4 and factors without help. Should a factorisation
fail anyway (another coherence model, a wider line), the stack is factored again with a diagonal
jitter of 1e-10 times the diagonal (TurbSim adds nothing and stops; in float32, where 1e-10 would
round away, 8 float32 epsilons); the JSON says whether that happened (jitter_used).

It prints one JSON object: median CPU and wall time per field (and per part), and sanity checks
that the work is the real thing: the sample sigma of u and v against the model's, and the sample
co-coherence of u at one spacing in the 0.5-1 Hz band against the model's PSD-weighted mean. One
field's sigma_u scatters by ~15 % (u's variance sits in the lowest bins, coherent over the whole
line, so the 64 points are far from 64 independent samples); over 30 fields it was 1.09-1.12.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
import scipy
import scipy.fft
from numpy.lib.stride_tricks import as_strided

import baseline_field as bf

POINTS, SAMPLES, DT_S = bf.POINTS, bf.SAMPLES, bf.DT_S
SPACING_M = 0.5
DECAY = (10.0, 6.5)  # Davenport C for u and v (wind/coherence.hpp defaults)
BAND_HZ = (0.5, 1.0)  # the band of the coherence check


def amplitudes():
    """Per-bin amplitude (sd of re and im, times N for irfft) of u and v for k = 1 .. N/2, the
    mean times N for the DC bin, and the one-sided variance S_k df of u for the checks."""
    bins = SAMPLES // 2 + 1
    df = 1.0 / (SAMPLES * DT_S)
    n_hz = np.arange(bins) * df
    ustar = bf.KAPPA * bf.MEAN_MS / math.log(bf.HEIGHT_M / bf.ROUGHNESS_M)
    unit = bf.olesen_g(n_hz[1:] * bf.HEIGHT_M / bf.MEAN_MS) / n_hz[1:]
    ustar_u = bf.SIGMA_U_MS / math.sqrt(float(np.sum(unit * df)))
    out = []
    for g, us, mean in ((bf.olesen_g, ustar_u, bf.MEAN_MS), (bf.kaimal_v_g, ustar, 0.0)):
        amp = bf.bin_amplitudes(g, us, n_hz, df)[1:] * SAMPLES
        var = us * us * g(n_hz[1:] * bf.HEIGHT_M / bf.MEAN_MS) / n_hz[1:] * df
        out.append({"amp": amp, "dc": mean * SAMPLES, "var": var})
    return n_hz[1:], out


def coherence_stack(n_hz, decay, dtype):
    """C[k, i, j] = exp(-decay n_k |i - j| dy / U), (N/2, M, M), contiguous."""
    lag = np.exp((-decay * SPACING_M / bf.MEAN_MS) * n_hz[:, None] * np.arange(POINTS)[None, :])
    v = np.concatenate([lag[:, :0:-1], lag], axis=1).astype(dtype)  # v[k, M-1+m] = lag[k, |m|]
    s0, s1 = v.strides
    return as_strided(v[:, POINTS - 1:], shape=(n_hz.size, POINTS, POINTS),
                      strides=(s0, -s1, s1)).copy()


def factor(n_hz, decay, dtype, flags):
    c = coherence_stack(n_hz, decay, dtype)
    try:
        return np.linalg.cholesky(c)
    except np.linalg.LinAlgError:
        flags["jitter_used"] = True
        jitter = max(1e-10, 8.0 * float(np.finfo(dtype).eps))  # relative: the diagonal is 1
        c += jitter * np.eye(POINTS, dtype=dtype)
        return np.linalg.cholesky(c)


def colour(rng, chol, tab, dtype):
    """One component's M series from its factors (N/2, M, M)."""
    half = chol.shape[0]
    g = rng.standard_normal((half, POINTS, 2), dtype=dtype)  # re, im of every (bin, point)
    x = np.matmul(chol, g)  # (N/2, M, 2)
    z = np.empty((POINTS, half + 1), dtype=np.complex64)
    z[:, 0] = tab["dc"]
    zr = z.view(np.float32).reshape(POINTS, half + 1, 2)
    zr[:, 1:, :] = (x * tab["amp"][:, None, None].astype(dtype)).transpose(1, 0, 2)
    z[:, -1] = z[:, -1].real  # the Nyquist bin of a real series is real (its re carries it all)
    return scipy.fft.irfft(z, n=SAMPLES, axis=1, workers=1)


def coherence_check(u, n_hz, var_u):
    """Sample co-coherence of neighbouring points in BAND_HZ, and the model's S-weighted mean."""
    x = scipy.fft.rfft(u - u.mean(axis=1, keepdims=True), axis=1, workers=1)[:, 1:]
    band = (n_hz >= BAND_HZ[0]) & (n_hz <= BAND_HZ[1])
    a, b = x[:-1, band], x[1:, band]
    sample = float(np.sum(a * np.conj(b)).real /
                   math.sqrt(float(np.sum(np.abs(a) ** 2) * np.sum(np.abs(b) ** 2))))
    coh = np.exp(-DECAY[0] * n_hz[band] * SPACING_M / bf.MEAN_MS)
    model = float(np.sum(var_u[band] * coh) / np.sum(var_u[band]))
    return sample, model


def linked_lapack():
    """The BLAS/LAPACK libraries numpy loaded (Debian picks them by update-alternatives)."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as fh:
            names = {line.split()[-1].rsplit("/", 1)[-1] for line in fh
                     if any(k in line for k in ("blas", "lapack", "atlas", "mkl"))}
        return sorted(n for n in names if n.startswith("lib"))
    except OSError:
        return []


def timed(f):
    c0, w0 = time.process_time(), time.perf_counter()
    r = f()
    return r, time.process_time() - c0, time.perf_counter() - w0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--dtype", choices=("float32", "float64"), default="float32")
    ap.add_argument("--cached-factor", action="store_true",
                    help="also time fields made from factors computed once")
    args = ap.parse_args()
    dtype = np.dtype(args.dtype).type
    rng = np.random.default_rng(1)
    n_hz, tabs = amplitudes()
    flags = {"jitter_used": False}

    def make():
        out, t_factor, t_colour = [], [0.0, 0.0], [0.0, 0.0]
        for tab, decay in zip(tabs, DECAY):
            chol, c, w = timed(lambda: factor(n_hz, decay, dtype, flags))
            t_factor[0] += c
            t_factor[1] += w
            series, c, w = timed(lambda: colour(rng, chol, tab, dtype))
            t_colour[0] += c
            t_colour[1] += w
            out.append(series)
        return out, t_factor, t_colour

    (u, v), _, _ = make()  # warm-up, and the sanity checks below
    assert u.dtype == np.float32 and v.dtype == np.float32
    cpu, wall, f_cpu, c_cpu = [], [], [], []
    for _ in range(max(1, args.repetitions)):
        (_, tf, tc), c, w = timed(make)
        cpu.append(c)
        wall.append(w)
        f_cpu.append(tf[0])
        c_cpu.append(tc[0])
    res = {"tool": "baseline_veers.py", "numpy": np.__version__, "scipy": scipy.__version__,
           "method": "Veers 1988: per-bin Toeplitz coherence matrix, batched np.linalg.cholesky "
                     "on the (N/2, M, M) stack, batched matmul colouring, scipy.fft.irfft "
                     "complex64 workers=1",
           "lapack": linked_lapack(), "dtype": args.dtype, "points": POINTS, "samples": SAMPLES, "spacing_m": SPACING_M,
           "decay_u": DECAY[0], "decay_v": DECAY[1], "repetitions": len(cpu),
           "cpu_s_per_field": float(np.median(cpu)), "wall_s_per_field": float(np.median(wall)),
           "factor_cpu_s_per_field": float(np.median(f_cpu)),
           "colour_fft_cpu_s_per_field": float(np.median(c_cpu)),
           "jitter_used": flags["jitter_used"],
           "u_mean_ms": float(np.mean(u)),
           "u_sigma_ms": float(np.sqrt(np.mean(np.var(u, axis=1)))),
           "v_sigma_ms": float(np.sqrt(np.mean(np.var(v, axis=1)))),
           "u_sigma_model_ms": float(math.sqrt(np.sum(tabs[0]["var"]))),
           "v_sigma_model_ms": float(math.sqrt(np.sum(tabs[1]["var"])))}
    sample, model = coherence_check(u, n_hz, tabs[0]["var"])
    res.update({"coherence_band_hz": list(BAND_HZ), "coherence_separation_m": SPACING_M,
                "u_coherence_sample": sample, "u_coherence_model": model})
    if args.cached_factor:
        chols = [factor(n_hz, d, dtype, flags) for d in DECAY]
        cc, cw = [], []
        for _ in range(max(1, args.repetitions)):
            _, c, w = timed(lambda: [colour(rng, h, t, dtype) for h, t in zip(chols, tabs)])
            cc.append(c)
            cw.append(w)
        res.update({"cached_factor_cpu_s_per_field": float(np.median(cc)),
                    "cached_factor_wall_s_per_field": float(np.median(cw))})
    json.dump(res, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
