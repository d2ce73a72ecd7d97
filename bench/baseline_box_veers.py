#!/usr/bin/python3
"""numpy baseline of an IEC Kaimal turbulence box by the Veers (1988) method, as TurbSim makes it.

Run with /usr/bin/python3. The case is the one of bench/turbsim_box.inp.in: TurbSim's "IECKAI"
model, IEC 61400-1 ed. 3, class B (I_ref = 0.14), NTM, hub 90 m, U_hub 15 m/s, a square y-z grid
5 m apart, dt 0.05 s, nt 12600 (630 s, periodic). Per frequency f_k = k / (nt dt), k = 1 .. nt/2,
TurbSim (CalcFourierCoeffs_IEC in TSsubs.f90) builds the coherence matrix of u over all
N = ny nz points, C_ij = exp(-12 sqrt((f r_ij / U_hub)^2 + (0.12 r_ij / L_c)^2)) (r the y-z
distance, L_c = 8.1 Lambda_1, Lambda_1 = 0.7 z_hub below 60 m, else 42 m), factors it by Cholesky
(LAPACK spotrf, single precision) and colours complex white noise with the factor, scaled by
sqrt(S_u(f) df / 2) per unit complex normal (IEC Kaimal S_u(f) = 4 sigma^2 (L_u/U) /
(1 + 6 f L_u/U)^(5/3), L_u = 8.1 Lambda_1, sigma_u = I_ref (0.75 U + 5.6)); one inverse real FFT
per point then gives the series. In IECKAI's defaults v and w have no coherence (SCMod2/3 =
"NONE"): they are independent points (sigma_v = 0.8 sigma_u, L_v = 2.7 Lambda_1; sigma_w =
0.5 sigma_u, L_w = 0.66 Lambda_1), made here too for completeness; they cost one scaled normal
per point and bin. The mean profile is the power law U_hub (z / z_hub)^0.2 in the DC bin.

The cost is the per-frequency work on the N x N matrix (Cholesky N^3/3, colouring N^2), so the
script times it per frequency on grids 5x5, 9x9 and 15x15 (N = 25, 81, 225): on every frequency
for 5x5, on the first frequencies k = 1 .. n for the larger grids (n >= 200, enough for
--target-s = 3 s a repetition, or all 6300 if they take less; the per-frequency cost does not
depend on k), median over >= 3 repetitions, more where that is needed for 3 s in all. It
fits t_per_freq = a N^b by least squares in log-log over the three grids and extrapolates to
31x31 (N = 961): t_per_freq(961) x 6300 frequencies, plus the measured per-point cost of the
inverse FFTs (3 components) and of the independent v and w coefficients, times 961. Because a
fit over N <= 225 still carries per-call overheads (its exponent is below the Cholesky's 3), it
also times a few frequencies directly at N = 961 (measured_31x31, the better estimate), and
--full-box makes the whole 31x31 box once and times it.

Fastest honest numpy version found here (nothing is kept between boxes; every box builds and
factors its nt/2 matrices again, as every TurbSim run does):
- r_ij depends only on (|iy_i - iy_j|, |iz_i - iz_j|), so each frequency needs only ny nz exp()
  and sqrt(); the N x N matrix is filled from that table with one np.take (same values as N^2
  exp() calls, which TurbSim makes).
- Cholesky: --cholesky lapack calls LAPACK ?potrf (scipy.linalg.lapack, the BLAS/LAPACK numpy
  and scipy load, OpenBLAS here) on each matrix in place: the symmetric C-order matrix is passed
  as its Fortran-order transpose, so nothing is copied. --cholesky numpy is np.linalg.cholesky on
  the stack of a chunk (no Python loop, but it copies every matrix and, in float32, ran 3-4x
  slower than spotrf at N = 961 here). --cholesky auto (the default) takes the faster at 31x31.
  Matrices go in chunks of at most ~64 MB.
- The PSD is the same at every point (IEC models), so chol(S_k df C_k) = sqrt(S_k df) chol(C_k):
  the coherence matrix is factored and the bin amplitude applied to the coloured noise (exact).
- The colouring is one batched matmul per chunk (re and im together), the transform
  scipy.fft.irfft over all points with workers=1.
- --dtype auto (the default) and --cholesky auto time every (dtype, Cholesky) pair on the first
  frequencies at 31x31 (--direct-frequencies, one repetition), check that each factors the
  worst-conditioned 31x31 matrix (the lowest frequency; its condition number is ~7e4, so float32
  succeeds without jitter) and use the fastest for everything; the JSON says which (dtype,
  cholesky) and what each pair took (trial). TurbSim itself factors in float32 (spotrf).
- OPENBLAS_NUM_THREADS, OMP_NUM_THREADS and MKL_NUM_THREADS are set to 1 before numpy is
  imported, so that the comparison with TurbSim (built without OpenMP) is single-threaded.
The C++ and TurbSim runs write files; this baseline writes nothing (it keeps the box in memory).
The figures depend on the BLAS/LAPACK numpy and scipy load, which Debian picks by
update-alternatives (reference, ATLAS or OpenBLAS): the JSON names the libraries (lapack) and,
for OpenBLAS, its kernel (openblas).

It prints one JSON object on stdout (grids, exponent, extrapolated_31x31_s, ...) and a human
summary on stderr. --check instead verifies the baseline's own output on a 5x5 grid, nt 4096,
pooled over several boxes: the sample sigma of u, v, w over points against the model's over the
band (within 10 %), and the sample co-coherence of u at the neighbour spacing (5 m, y and z
neighbours) in a low band against the model's PSD-weighted mean (within 0.05); PASS or FAIL.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy loads its BLAS: single-threaded like TurbSim

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.fft  # noqa: E402
import scipy.linalg.lapack  # noqa: E402

HUB_M, U_HUB_MS, DT_S, NT, SPACING_M = 90.0, 15.0, 0.05, 12600, 5.0
I_REF, PLEXP = 0.14, 0.2  # class B (ed. 3); TurbSim's default power law exponent for IEC NTM
LAMBDA1_M = 0.7 * HUB_M if HUB_M < 60.0 else 42.0
LC_M = 8.1 * LAMBDA1_M
COH_A, COH_B = 12.0, 0.12 / LC_M  # TurbSim InCDec1 / InCohB1 for IEC ed. 3 ("12.0 0.353E-03")
SIGMA_U = I_REF * (0.75 * U_HUB_MS + 5.6)
# (sigma, integral length) of u, v, w: IEC 61400-1 ed. 3 Kaimal (Table B.1)
COMPONENTS = ((SIGMA_U, 8.1 * LAMBDA1_M), (0.8 * SIGMA_U, 2.7 * LAMBDA1_M),
              (0.5 * SIGMA_U, 0.66 * LAMBDA1_M))
GRIDS = (5, 9, 15)
TARGET_N = 31
CHUNK_BYTES = 64 << 20
CHECK_BAND_HZ = (0.05, 0.2)


def kaimal(f, sigma, length):
    """One-sided IEC Kaimal PSD [m^2/s^2/Hz]."""
    lu = length / U_HUB_MS
    return 4.0 * sigma * sigma * lu / (1.0 + 6.0 * f * lu) ** (5.0 / 3.0)


class Box:
    """One square grid (n x n points, iy fastest as in TurbSim) and one series length."""

    def __init__(self, n, nt, dtype, cholesky="lapack"):
        self.n, self.nt, self.dtype, self.cholesky = n, nt, np.dtype(dtype), cholesky
        self.points = n * n
        self.half = nt // 2
        self.df = 1.0 / (nt * DT_S)
        self.freq = np.arange(self.half + 1) * self.df  # bins 0 .. nt/2
        iy, iz = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
        iy, iz = iy.ravel(), iz.ravel()  # point p = iz * n + iy
        self.z_m = HUB_M + (iz - (n - 1) / 2.0) * SPACING_M
        # distinct distances r(a, b) = spacing * sqrt(a^2 + b^2), a = |d iy|, b = |d iz|
        a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        self.r_tab = (SPACING_M * np.hypot(a, b)).ravel()  # index a * n + b
        self.index = (np.abs(iy[:, None] - iy[None, :]) * n +
                      np.abs(iz[:, None] - iz[None, :])).astype(np.intp)
        itemsize = self.dtype.itemsize
        self.chunk = max(1, int(CHUNK_BYTES // (self.points * self.points * itemsize)))
        # per-bin amplitudes of re and im (sd) for an irfft that divides by nt: the variance
        # of bin k is S_k df; the real Nyquist bin carries it all in its real part
        self.amp = []
        for sigma, length in COMPONENTS:
            s = np.zeros(self.half + 1)
            s[1:] = kaimal(self.freq[1:], sigma, length) * self.df
            amp = 0.5 * nt * np.sqrt(s)
            amp[-1] = nt * math.sqrt(s[-1])
            self.amp.append((amp, s))
        self.mean = U_HUB_MS * (self.z_m / HUB_M) ** PLEXP

    def coherence(self, k0, k1):
        """C[k, i, j] for bins k0 .. k1-1 (>= 1), (k1-k0, N, N) contiguous, in self.dtype."""
        f = self.freq[k0:k1, None]
        r = self.r_tab[None, :]
        tab = np.exp(-COH_A * np.sqrt((f * r / U_HUB_MS) ** 2 + (COH_B * r) ** 2))
        return np.take(tab.astype(self.dtype), self.index, axis=1)

    def factor(self, c):
        """Lower Cholesky factors L of the stack c (k, N, N), L L^T = c; c is overwritten."""
        if self.cholesky == "numpy":
            return np.linalg.cholesky(c)
        potrf = (scipy.linalg.lapack.spotrf if self.dtype == np.float32
                 else scipy.linalg.lapack.dpotrf)
        for i in range(c.shape[0]):
            # c[i] is symmetric, so c[i].T is the same matrix in Fortran order: LAPACK factors
            # it in place (no copy), L in its lower triangle, the rest zeroed (clean=1).
            f, info = potrf(c[i].T, lower=1, overwrite_a=1, clean=1)
            if info != 0:
                raise np.linalg.LinAlgError(f"potrf info {info} at bin {i}")
            if not np.shares_memory(f, c[i]):
                c[i].T[...] = f
        return c.transpose(0, 2, 1)  # C order view of the Fortran-order lower factors

    def u_coefficients(self, rng, k0, k1, out):
        """Coloured Fourier coefficients of u for bins k0 .. k1-1 into out (N, nt/2+1) complex."""
        amp = self.amp[0][0]
        view = out.view(self.dtype).reshape(self.points, self.half + 1, 2)
        for c0 in range(k0, k1, self.chunk):
            c1 = min(k1, c0 + self.chunk)
            chol = self.factor(self.coherence(c0, c1))
            g = rng.standard_normal((c1 - c0, self.points, 2), dtype=self.dtype)
            x = np.matmul(chol, g)  # (bins, N, 2)
            x *= amp[c0:c1, None, None].astype(self.dtype)
            view[:, c0:c1, :] = x.transpose(1, 0, 2)
        if k1 == self.half + 1:
            out[:, self.half] = out[:, self.half].real  # a real series' Nyquist bin is real

    def independent_coefficients(self, rng, comp, out):
        """v or w: independent points, (N, nt/2+1) complex."""
        amp = self.amp[comp][0].astype(self.dtype)
        view = out.view(self.dtype).reshape(self.points, self.half + 1, 2)
        view[...] = rng.standard_normal((self.points, self.half + 1, 2), dtype=self.dtype)
        view *= amp[None, :, None]
        out[:, 0] = 0.0
        out[:, self.half] = out[:, self.half].real

    def complex_dtype(self):
        return np.complex64 if self.dtype == np.float32 else np.complex128

    def make(self, rng):
        """The whole box: u, v, w as (N, nt) arrays."""
        series = []
        for comp in range(3):
            z = np.empty((self.points, self.half + 1), dtype=self.complex_dtype())
            if comp == 0:
                self.u_coefficients(rng, 1, self.half + 1, z)
                z[:, 0] = self.mean * self.nt
            else:
                self.independent_coefficients(rng, comp, z)
            series.append(scipy.fft.irfft(z, n=self.nt, axis=1, workers=1))
        return series


def timed(f):
    c0, w0 = time.process_time(), time.perf_counter()
    r = f()
    return r, time.process_time() - c0, time.perf_counter() - w0


def time_frequencies(box, rng, nfreq, reps, target_s=0.0):
    """Median CPU and wall seconds per frequency of u's per-frequency work over bins 1 .. nfreq,
    over reps repetitions, or more if that is needed for target_s of work in all (at most 100)."""
    out = np.zeros((box.points, box.half + 1), dtype=box.complex_dtype())
    _, c, _ = timed(lambda: box.u_coefficients(rng, 1, nfreq + 1, out))  # warm-up
    reps = min(100, max(reps, int(math.ceil(target_s / max(c, 1e-9)))))
    cpu, wall = [], []
    for _ in range(reps):
        _, c, w = timed(lambda: box.u_coefficients(rng, 1, nfreq + 1, out))
        cpu.append(c / nfreq)
        wall.append(w / nfreq)
    return float(np.median(cpu)), float(np.median(wall)), reps


def choose_nfreq(box, rng, target_s, minimum):
    """Enough frequencies for target_s of work a repetition (all of them if that is less)."""
    probe = min(box.half, max(8, box.chunk))
    cpu, _, _ = time_frequencies(box, rng, probe, 1)
    return min(box.half, max(minimum, int(math.ceil(target_s / max(cpu, 1e-9)))))


def time_points(box, rng, reps):
    """Per-point CPU seconds of one component's irfft and of one independent component's
    coefficients (normals and scaling), median over reps, on box's grid."""
    z = np.empty((box.points, box.half + 1), dtype=box.complex_dtype())
    box.independent_coefficients(rng, 1, z)
    scipy.fft.irfft(z, n=box.nt, axis=1, workers=1)
    t_fft, t_coef = [], []
    for _ in range(reps):
        _, c, _ = timed(lambda: box.independent_coefficients(rng, 1, z))
        t_coef.append(c / box.points)
        _, c, _ = timed(lambda: scipy.fft.irfft(z, n=box.nt, axis=1, workers=1))
        t_fft.append(c / box.points)
    return float(np.median(t_fft)), float(np.median(t_coef))


def lowest_bin_cond(n):
    """Condition number of the lowest-frequency (worst-conditioned) coherence matrix."""
    return float(np.linalg.cond(Box(n, NT, "float64").coherence(1, 2)[0]))


def factors_ok(n, dtype, cholesky):
    """Whether the lowest-frequency coherence matrix factors in dtype."""
    box = Box(n, NT, dtype, cholesky)
    try:
        box.factor(box.coherence(1, 2))
        return True
    except np.linalg.LinAlgError:
        return False


def linked_lapack():
    """The BLAS/LAPACK libraries numpy loaded (Debian picks them by update-alternatives)."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as fh:
            names = {line.split()[-1] for line in fh
                     if any(k in line for k in ("blas", "lapack", "atlas", "mkl"))}
        return sorted(n for n in names if n.rsplit("/", 1)[-1].startswith("lib"))
    except OSError:
        return []


def openblas_info():
    """OpenBLAS's configuration and kernel, if numpy loaded OpenBLAS."""
    import ctypes
    for path in linked_lapack():
        if "libopenblas" in path:
            try:
                lib = ctypes.CDLL(path)
                lib.openblas_get_config.restype = ctypes.c_char_p
                lib.openblas_get_corename.restype = ctypes.c_char_p
                return {"config": lib.openblas_get_config().decode(),
                        "core": lib.openblas_get_corename().decode(),
                        "threads": int(lib.openblas_get_num_threads())}
            except (OSError, AttributeError):
                return None
    return None


def log(msg):
    sys.stderr.write(msg + "\n")
    sys.stderr.flush()


def choose_method(rng, dtypes, choleskys, frequencies):
    """The (dtype, cholesky) pair that is fastest at 31x31 (timed on the first frequencies) of
    those that factor its lowest-frequency matrix."""
    trial = {}
    cond = lowest_bin_cond(TARGET_N)
    for dtype in dtypes:
        for chol in choleskys:
            ok = factors_ok(TARGET_N, dtype, chol)
            entry = {"dtype": dtype, "cholesky": chol, "factors_31x31_lowest_bin": ok,
                     "cond_31x31_lowest_bin": cond}
            if ok:
                box = Box(TARGET_N, NT, dtype, chol)
                nfreq = min(box.half, max(frequencies, box.chunk))
                cpu, wall, reps = time_frequencies(box, rng, nfreq, 1)
                entry.update({"frequencies_timed": nfreq, "cpu_s_per_freq_31x31": cpu})
                log(f"trial {dtype} {chol}: 31x31 {cpu * 1e3:.3f} ms/freq CPU over {nfreq} "
                    f"frequencies (lowest bin cond {cond:.3g})")
            else:
                log(f"trial {dtype} {chol}: the 31x31 lowest bin does not factor")
            trial[f"{dtype}/{chol}"] = entry
    usable = [e for e in trial.values() if e["factors_31x31_lowest_bin"]]
    if not usable:
        sys.exit("no dtype factors the 31x31 lowest-frequency matrix")
    best = min(usable, key=lambda e: e["cpu_s_per_freq_31x31"])
    return best["dtype"], best["cholesky"], trial


def run_benchmark(args):
    rng = np.random.default_rng(1)
    dtypes = ("float32", "float64") if args.dtype == "auto" else (args.dtype,)
    choleskys = ("lapack", "numpy") if args.cholesky == "auto" else (args.cholesky,)
    dtype, chol, trial = choose_method(rng, dtypes, choleskys, args.direct_frequencies)
    log(f"using {dtype} {chol}")
    grids = []
    for n in GRIDS:
        box = Box(n, NT, dtype, chol)
        minimum = box.half if n == GRIDS[0] else 200
        nfreq = choose_nfreq(box, rng, args.target_s, minimum)
        cpu, wall, reps = time_frequencies(box, rng, nfreq, args.repetitions, args.target_s)
        grids.append({"grid": f"{n}x{n}", "points": box.points, "frequencies_timed": nfreq,
                      "repetitions": reps, "chunk": box.chunk,
                      "cpu_s_per_freq": cpu, "wall_s_per_freq": wall})
        log(f"{n}x{n} (N={box.points}): {cpu * 1e3:.4f} ms/freq CPU, {wall * 1e3:.4f} wall, "
            f"over {nfreq} frequencies x {reps}")
    n_log = np.log([g["points"] for g in grids])
    b, log_a = np.polyfit(n_log, np.log([g["cpu_s_per_freq"] for g in grids]), 1)
    bw, log_aw = np.polyfit(n_log, np.log([g["wall_s_per_freq"] for g in grids]), 1)
    n_target = TARGET_N * TARGET_N
    t_freq = math.exp(log_a) * n_target ** b
    t_freq_wall = math.exp(log_aw) * n_target ** bw
    box15 = Box(GRIDS[-1], NT, dtype, chol)
    t_fft, t_coef = time_points(box15, rng, max(3, args.repetitions))
    points_s = n_target * (3.0 * t_fft + 2.0 * t_coef)
    half = NT // 2
    res = {"tool": "baseline_box_veers.py", "numpy_version": np.__version__,
           "scipy_version": scipy.__version__, "lapack": linked_lapack(),
           "openblas": openblas_info(),
           "method": "Veers 1988 as TurbSim IECKAI: per-frequency N x N IEC ed.3 coherence "
                     "(ny nz exp, np.take), Cholesky per frequency (" +
                     ("scipy.linalg.lapack ?potrf in place" if chol == "lapack"
                      else "np.linalg.cholesky on stacks") +
                     "), batched matmul colouring, scipy.fft.irfft workers=1; v, w independent",
           "dtype": dtype, "cholesky": chol, "trial": trial,
           "case": {"model": "IECKAI", "iec": "61400-1 ed3", "class": "B", "i_ref": I_REF,
                    "hub_m": HUB_M, "u_hub_ms": U_HUB_MS, "dt_s": DT_S, "nt": NT,
                    "frequencies": half, "spacing_m": SPACING_M, "lambda1_m": LAMBDA1_M,
                    "lc_m": LC_M, "coh_a": COH_A, "coh_b_per_m": COH_B, "sigma_u_ms": SIGMA_U},
           "grids": grids, "exponent": float(b), "prefactor_s": math.exp(log_a),
           "exponent_wall": float(bw),
           "irfft_cpu_s_per_point": t_fft, "independent_coef_cpu_s_per_point": t_coef,
           "points_part_31x31_s": points_s,
           "extrapolated_31x31_s_per_freq": t_freq,
           "extrapolated_31x31_s": t_freq * half + points_s,
           "extrapolated_31x31_wall_s": t_freq_wall * half + points_s}
    log(f"fit t = a N^b: b = {b:.3f} (wall {bw:.3f}); 31x31: {t_freq * 1e3:.3f} ms/freq -> "
        f"{res['extrapolated_31x31_s']:.1f} s CPU a box ({points_s:.2f} s of it FFT and v, w)")
    if args.direct_frequencies > 0:
        box = Box(TARGET_N, NT, dtype, chol)
        nfreq = min(half, max(args.direct_frequencies, box.chunk))
        cpu, wall, reps = time_frequencies(box, rng, nfreq, args.repetitions)
        res["measured_31x31"] = {"frequencies_timed": nfreq, "repetitions": reps,
                                 "chunk": box.chunk, "cpu_s_per_freq": cpu,
                                 "wall_s_per_freq": wall,
                                 "box_s": cpu * half + points_s,
                                 "box_wall_s": wall * half + points_s}
        log(f"31x31 measured on {nfreq} frequencies x {reps}: {cpu * 1e3:.3f} ms/freq CPU -> "
            f"{res['measured_31x31']['box_s']:.1f} s CPU a box")
    if args.full_box:
        box = Box(TARGET_N, NT, dtype, chol)
        (u, v, w), c, wl = timed(lambda: box.make(rng))
        res["full_31x31"] = {"cpu_s": c, "wall_s": wl,
                             "u_sigma_ms": float(np.sqrt(np.mean(np.var(u, axis=1)))),
                             "v_sigma_ms": float(np.sqrt(np.mean(np.var(v, axis=1)))),
                             "w_sigma_ms": float(np.sqrt(np.mean(np.var(w, axis=1)))),
                             "u_sigma_model_ms": math.sqrt(float(np.sum(box.amp[0][1])))}
        log(f"31x31 full box: {c:.1f} s CPU, {wl:.1f} s wall")
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--dtype", choices=("auto", "float32", "float64"), default="auto")
    ap.add_argument("--cholesky", choices=("auto", "lapack", "numpy"), default="auto",
                    help="lapack: scipy.linalg.lapack ?potrf per matrix in place; numpy: "
                         "np.linalg.cholesky on stacks; auto: the faster at 31x31")
    ap.add_argument("--target-s", type=float, default=3.0,
                    help="seconds of work a repetition on each grid (default 3)")
    ap.add_argument("--direct-frequencies", type=int, default=40,
                    help="frequencies timed directly at 31x31 (0: none; default 40)")
    ap.add_argument("--full-box", action="store_true",
                    help="also make and time one whole 31x31 box (about as long as TurbSim)")
    ap.add_argument("--check", action="store_true",
                    help="check the baseline's own output on 5x5, nt 4096; print PASS/FAIL")
    ap.add_argument("--check-boxes", type=int, default=40)
    args = ap.parse_args()
    args.repetitions = max(3, args.repetitions)
    if args.check:
        import baseline_box_veers_check  # noqa: E402 (only --check needs it)
        res, passed = baseline_box_veers_check.check(args, sys.modules[__name__])
    else:
        res, passed = run_benchmark(args), True
    res["loadavg"] = open("/proc/loadavg", encoding="ascii").read().split()[:3]
    json.dump(res, sys.stdout, indent=1)
    sys.stdout.write("\n")
    sys.exit(0 if passed else 1)


if __name__ == "__main__":
    main()
