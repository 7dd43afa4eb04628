"""Timestep convergence of finite-rate shear: which dt keeps the physics of Table I's 0.002?

For each parameter set (default Table I's I and III), N disks, seeds, shear rates and time
steps, every seed's packing is prepared once (the preparation has its own time step,
``prep_dt``, so every dt shears the same packing), sheared at each (rate, dt) to
``--strain-max``, and analysed as the campaign does (SI epsilon, one-contact rattlers). The
script then compares every dt against the smallest one (Table I's 0.002) on the observables
the figures use:

* per run, the means over frames with strain > ``--strain-min`` of the shear stress, the
  pressure P, Z, Z_NR, n_m and Z_mu;
* the shear-stress curve sigma_xy(gamma) in strain bins of 0.05 (its largest deviation);
* P_inf binned by Z_mu (bins of 0.05, the showcase's), and the Z_mu at which it first
  reaches 1/2 (interpolated per seed).

A dt *agrees* on a quantity when its seed mean differs from the reference's by less than
twice the combined standard error over seeds (sqrt(sem_dt^2 + sem_ref^2)): within the
seed-to-seed scatter. It is *converged* when the difference is moreover below one standard
error of the reference: switching to it moves no result by more than the study's own
uncertainty at Table I's dt. For each verdict the largest dt that earns it on every quantity,
at every rate, with every smaller dt earning it too, is printed per set. Runs resume where
they stopped, and a finished run is not redone, so the script can be stopped and started
again.

    nice -n 10 python benchmarks/dt_convergence.py                    # docs/guide/timestep.md
    python benchmarks/dt_convergence.py --report                      # tables from the runs
    python benchmarks/dt_convergence.py --modes                       # fastest linear mode

``--modes`` linearises the last frame of every reference run (contact springs k_n, k_t with
the disks' rotation, no Coulomb cap: the stiffest the network can be) and prints the largest
angular frequency omega_max of M^-1 K and the velocity-Verlet limit 2 / omega_max, beside
the damping terms of jamflow's bound (``ParameterSet.dt_bounds``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from jamflow.analysis.run import analyze_run
from jamflow.io.runfile import open_run
from jamflow.params import get_parameter_set
from jamflow.simulate import prepare_packing, run_simulation

OBSERVABLES = ("shear_stress", "pressure", "Z", "Z_NR", "n_m", "Z_mu")
SIGMA_BIN = 0.05
ZMU_BIN = 0.05


def run_dir(root: Path, set_name: str, rate: float, dt: float, seed: int) -> Path:
    return root / set_name / f"rate~{rate:.0e}" / f"dt~{dt:g}" / f"seed~{seed}"


def dts_for(set_name: str, args) -> list[float]:
    """The time steps of a set: ``--dts`` up to jamflow's stability bound, and the bound
    itself (rounded down to 4 digits) when ``--up-to-bound``."""
    bound = get_parameter_set(set_name, {"N": args.N}).dt_max
    dts = sorted(dt for dt in args.dts if dt <= bound)
    if args.up_to_bound:
        top = math.floor(bound * 1e4 / 10 ** math.floor(math.log10(bound) + 1)) \
            * 10 ** math.floor(math.log10(bound) + 1) / 1e4
        if top > dts[-1]:
            dts.append(top)
    return dts


def studied_dts(root: Path, set_name: str, rate: float) -> list[float]:
    """Every dt with runs of a set and rate under ``root``: the report covers what was run,
    also a dt that a later, stricter stability bound would refuse to run today."""
    base = root / set_name / f"rate~{rate:.0e}"
    return sorted(float(d.name.removeprefix("dt~")) for d in base.glob("dt~*") if d.is_dir())


def packing_path(root: Path, set_name: str, seed: int) -> Path:
    return root / set_name / "packings" / f"seed~{seed}.h5"


def _complete(path: Path) -> bool:
    if not path.exists():
        return False
    try:
        with open_run(path) as run:
            return run.attrs.get("status") == "complete"
    except (OSError, ValueError):  # not an HDF5 file yet, or being written
        return False


def simulate_all(args, root: Path) -> None:
    """Prepare the packings, then every (set, rate, dt, seed) run not yet complete, cheapest
    (fastest rate, largest dt) first so that a partial study already says something."""
    jobs = [(s, r, dt, seed) for r in sorted(args.rates, reverse=True)
            for s in args.sets for dt in sorted(dts_for(s, args), reverse=True)
            for seed in args.seeds]
    for set_name in args.sets:
        for seed in args.seeds:
            pack = packing_path(root, set_name, seed)
            if not _complete(pack):
                pack.parent.mkdir(parents=True, exist_ok=True)
                prepare_packing(set_name, seed, pack, overrides={"N": args.N}, overwrite=True,
                                progress=False)
    for k, (set_name, rate, dt, seed) in enumerate(jobs):
        d = run_dir(root, set_name, rate, dt, seed)
        out = d / "run.h5"
        table = d / "frames.csv"
        t0 = time.monotonic()
        if not _complete(out):
            d.mkdir(parents=True, exist_ok=True)
            run_simulation(set_name, seed=seed, protocol="finite_rate", rate=rate,
                           strain_max=args.strain_max, frame_interval=args.frame_interval,
                           out=out, overrides={"N": args.N, "dt": dt}, resume=out.exists(),
                           packing=packing_path(root, set_name, seed), progress=False)
        if not table.exists():
            analyze_run(out).to_csv(table, index=False)
        print(f"[{k + 1}/{len(jobs)}] set {set_name} rate {rate:g} dt {dt:g} seed {seed}: "
              f"{time.monotonic() - t0:.0f} s", flush=True)


def load_tables(args, root: Path) -> pd.DataFrame:
    parts = []
    for set_name in args.sets:
        for rate in args.rates:
            for dt in studied_dts(root, set_name, rate):
                for seed in args.seeds:
                    t = run_dir(root, set_name, rate, dt, seed) / "frames.csv"
                    if t.exists():
                        df = pd.read_csv(t)
                        df["set"], df["dt"] = set_name, dt
                        parts.append(df)
    if not parts:
        raise SystemExit(f"no analysed runs under {root}")
    return pd.concat(parts, ignore_index=True)


def half_rise(zmu: np.ndarray, pinf: np.ndarray, width: float = ZMU_BIN) -> float:
    """Z_mu at which P_inf, binned by Z_mu, first reaches 1/2 (linear interpolation between
    bin centres); NaN when it never does."""
    ok = np.isfinite(zmu)
    zmu, pinf = zmu[ok], pinf[ok]
    if zmu.size == 0:
        return math.nan
    bins = np.floor(zmu / width).astype(int)
    centres, means = [], []
    for b in np.unique(bins):
        centres.append((b + 0.5) * width)
        means.append(pinf[bins == b].mean())
    for k in range(len(means)):
        if means[k] >= 0.5:
            if k == 0:
                return centres[0]
            x0, x1, y0, y1 = centres[k - 1], centres[k], means[k - 1], means[k]
            return x0 + (0.5 - y0) * (x1 - x0) / (y1 - y0)
    return math.nan


def per_seed(df: pd.DataFrame, strain_min: float) -> pd.DataFrame:
    """One row per (set, rate, dt, seed): the strain means, sigma_xy(gamma) bins, half rise."""
    rows = []
    for (s, rate, dt, seed), g in df.groupby(["set", "rate", "dt", "seed"]):
        late = g[g["strain"] > strain_min]
        row = {"set": s, "rate": rate, "dt": dt, "seed": seed, "frames": len(g)}
        for q in OBSERVABLES:
            row[q] = late[q].mean()
        row["Zmu_half"] = half_rise(g["Z_mu"].to_numpy(), g["P_inf"].to_numpy())
        sb = np.floor(g["strain"].to_numpy() / SIGMA_BIN + 1e-9).astype(int)
        for b in np.unique(sb):
            row[f"sxy@{b}"] = g["shear_stress"].to_numpy()[sb == b].mean()
        rows.append(row)
    return pd.DataFrame(rows)


def compare(seeds: pd.DataFrame, frames: pd.DataFrame, ref_dt: float) -> pd.DataFrame:
    """Per (set, rate, dt): each quantity's seed mean and standard error, its deviation from
    ref_dt in units of the combined standard error (``dev_``), its shift in units of the
    reference's standard error (``shift_``), and the two verdicts (see :func:`verdicts`)."""
    out = []
    for (s, rate), g in seeds.groupby(["set", "rate"]):
        ref = g[g["dt"] == ref_dt]
        if ref.empty:
            continue
        for dt, h in g.groupby("dt"):
            row = {"set": s, "rate": rate, "dt": dt, "seeds": len(h), "ref_seeds": len(ref)}
            for q in OBSERVABLES + ("Zmu_half",):
                a, b = h[q].dropna(), ref[q].dropna()
                row["undefined_" + q] = a.empty and b.empty
                row[q] = a.mean()
                row[q + "_sem"] = _sem(a)
                row["dev_" + q] = _dev(a, b)
                row["shift_" + q] = _shift(a, b)
            # the curves: root mean square over their bins (strain, Z_mu)
            sig = [c for c in g.columns if c.startswith("sxy@")]
            pairs = [(h[c].dropna(), ref[c].dropna()) for c in sig]
            row["dev_sxy(gamma)"] = _rms([_dev(a, b) for a, b in pairs])
            row["shift_sxy(gamma)"] = _rms([_shift(a, b) for a, b in pairs])
            pairs = _pinf_bins(frames, s, rate, dt, ref_dt)
            row["dev_P_inf(Z_mu)"] = _rms([_dev(a, b) for a, b in pairs])
            row["shift_P_inf(Z_mu)"] = _rms([_shift(a, b) for a, b in pairs])
            row["agrees"], row["converged"] = verdicts(row)
            out.append(row)
    return pd.DataFrame(out)


def verdicts(row: dict) -> tuple[bool, bool]:
    """(agrees, converged). *agrees*: every quantity's seed mean is within twice the combined
    standard error of the reference's (|dev| < 2; for a curve, the root mean square over its
    bins); *converged*: moreover within one standard error of the reference itself
    (|shift| < 1), so that the larger dt moves no result by more than the study's own
    uncertainty at Table I's dt. A quantity without two seeds on both sides fails both."""
    # a quantity that no seed defines at either dt (Z_mu_half when P_inf never reaches 1/2)
    # compares nothing and is left out
    defined = [k[4:] for k in row if k.startswith("dev_")
               and not row.get("undefined_" + k[4:], False)]
    agrees = all(math.isfinite(row["dev_" + q]) and abs(row["dev_" + q]) < 2 for q in defined)
    return agrees, agrees and all(math.isfinite(row["shift_" + q])
                                  and abs(row["shift_" + q]) < 1 for q in defined)


def _sem(a: pd.Series) -> float:
    return a.std(ddof=1) / math.sqrt(len(a)) if len(a) > 1 else math.nan


def _dev(a: pd.Series, b: pd.Series) -> float:
    """(mean a - mean b) / sqrt(sem a^2 + sem b^2); 0 when both are exactly equal."""
    if len(a) < 2 or len(b) < 2:
        return math.nan
    return _ratio(a.mean() - b.mean(), math.hypot(_sem(a), _sem(b)))


def _shift(a: pd.Series, b: pd.Series) -> float:
    """(mean a - mean b) / sem b: the shift in units of the reference's standard error."""
    if len(a) < 2 or len(b) < 2:
        return math.nan
    return _ratio(a.mean() - b.mean(), _sem(b))


def _ratio(diff: float, err: float) -> float:
    if err == 0:
        return 0.0 if diff == 0 else math.inf
    return diff / err


def _rms(values: list[float]) -> float:
    v = [x for x in values if math.isfinite(x)]
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else math.nan


def _pinf_bins(frames: pd.DataFrame, s: str, rate: float, dt: float, ref_dt: float
               ) -> list[tuple[pd.Series, pd.Series]]:
    """Per Z_mu bin held by >= 2 seeds at both dt, the seed means of P_inf in the bin (the
    figure's curve), at dt and at ref_dt."""
    def binned(d):
        g = frames[(frames["set"] == s) & (frames["rate"] == rate) & (frames["dt"] == d)]
        g = g[np.isfinite(g["Z_mu"])]
        b = np.floor(g["Z_mu"] / ZMU_BIN).astype(int)
        return g.assign(bin=b).groupby(["bin", "seed"])["P_inf"].mean()

    a, r = binned(dt), binned(ref_dt)
    out = []
    for b in sorted(set(a.index.get_level_values(0)) & set(r.index.get_level_values(0))):
        da, dr = a.loc[b], r.loc[b]
        if len(da) >= 2 and len(dr) >= 2:
            out.append((da, dr))
    return out


def report(args, root: Path) -> int:
    frames = load_tables(args, root)
    seeds = per_seed(frames, args.strain_min)
    ref_dt = min(args.dts)
    table = compare(seeds, frames, ref_dt)
    print(f"seed means over frames with strain > {args.strain_min} (+- standard error over "
          f"seeds); Z_mu_half: Z_mu where P_inf binned by {ZMU_BIN} first reaches 1/2")
    print(f"dev: (value - value at dt {ref_dt:g}) / combined standard error; shift: the same "
          "over the reference's standard error; curves (sigma_xy(gamma) in strain bins of "
          f"{SIGMA_BIN}, P_inf(Z_mu)) by the root mean square over their bins")
    cols = ("shear_stress", "pressure", "Z", "Z_NR", "n_m", "Z_mu", "Zmu_half")
    print(f"{'set':<4} {'rate':>7} {'dt':>6} {'seeds':>5} "
          + " ".join(f"{c:>15}" for c in cols) + "  max|dev|  max|shift| (which)  verdict")
    for _, r in table.sort_values(["set", "rate", "dt"], ascending=[True, False, True]).iterrows():
        vals = " ".join(f"{_pm(r[c], r[c + '_sem']):>15}" for c in cols)
        devs = {k[4:]: v for k, v in r.items() if k.startswith("dev_") and np.isfinite(v)}
        shifts = {k[6:]: v for k, v in r.items() if k.startswith("shift_") and np.isfinite(v)}
        wd = max((abs(v) for v in devs.values()), default=math.nan)
        worst = max(shifts, key=lambda k: abs(shifts[k])) if shifts else "-"
        ws = abs(shifts[worst]) if shifts else math.nan
        verdict = "converged" if r["converged"] else "agrees" if r["agrees"] else "NO"
        print(f"{r['set']:<4} {r['rate']:>7.0e} {r['dt']:>6g} {int(r['seeds']):>5} {vals}"
              f"  {wd:8.2f}  {ws:10.2f} ({worst})  {verdict}")
    print()
    for s, g in table.groupby("set"):
        ps = get_parameter_set(s, {"N": args.N})
        line = f"set {s}:"
        for verdict in ("agrees", "converged"):
            best = None
            for dt in sorted(g["dt"].unique()):
                at = g[g["dt"] == dt]
                if len(at) == len(args.rates) and at[verdict].all():
                    best = dt
                else:
                    break
            line += (f" largest dt that {verdict} at every rate: "
                     + (f"{best:g} ({best / ref_dt:g}x fewer steps);" if best else "none;"))
        print(f"{line} jamflow's bound {ps.dt_max:.4g}")
    return 0


def _pm(v: float, e: float) -> str:
    if not np.isfinite(v):
        return "-"
    digits = 4 if abs(v) < 0.1 else 3
    return f"{v:.{digits}f}+-{e:.{digits}f}" if np.isfinite(e) else f"{v:.{digits}f}"


# ------------------------------------------------------------------ the fastest linear mode
def stiffness_matrix(fr, k_n: float, k_t: float):
    """Sparse 3N x 3N stiffness (x, y, theta per disk) of a frame's contacts: normal springs
    k_n and tangential springs k_t at the contact point (lever r_i, r_j), no Coulomb cap.

    Returns (K, masses) with the diagonal of M (m, m, I = m r^2 / 2) as a (3N,) array.
    """
    from scipy import sparse

    ci, cj, b = fr["ci"], fr["cj"], fr["branch"]
    r, m = fr["radius"], fr["mass"]
    n = b / np.linalg.norm(b, axis=1)[:, None]      # from ci towards cj
    t = np.stack([-n[:, 1], n[:, 0]], axis=1)
    rows, cols, vals = [], [], []
    # relative contact displacement (cj minus ci): normal n.(u_j - u_i); tangential
    # t.(u_j - u_i) - (r_i th_i + r_j th_j)
    for k_c, vec in ((k_n, "n"), (k_t, "t")):
        d = n if vec == "n" else t
        idx = np.stack([3 * ci, 3 * ci + 1, 3 * ci + 2, 3 * cj, 3 * cj + 1, 3 * cj + 2], 1)
        zero = np.zeros(len(ci))
        if vec == "n":
            coef = np.stack([-d[:, 0], -d[:, 1], zero, d[:, 0], d[:, 1], zero], 1)
        else:
            coef = np.stack([-d[:, 0], -d[:, 1], -r[ci], d[:, 0], d[:, 1], -r[cj]], 1)
        for a in range(6):
            for c in range(6):
                rows.append(idx[:, a])
                cols.append(idx[:, c])
                vals.append(k_c * coef[:, a] * coef[:, c])
    nd = 3 * len(r)
    K = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(nd, nd))
    masses = np.repeat(m, 3).astype(float)
    masses[2::3] = 0.5 * m * r * r
    return K, masses


def fastest_mode(fr, k_n: float, k_t: float) -> float:
    """omega_max: the square root of the largest eigenvalue of M^-1/2 K M^-1/2."""
    from scipy import sparse
    from scipy.sparse.linalg import eigsh

    K, masses = stiffness_matrix(fr, k_n, k_t)
    s = sparse.diags(1 / np.sqrt(masses))
    lam = eigsh(s @ K @ s, k=1, which="LA", return_eigenvectors=False)[0]
    return math.sqrt(lam)


def modes(args, root: Path) -> int:
    ref_dt = min(args.dts)
    print("omega_max of the last frame of every reference run (dt "
          f"{ref_dt:g}); Verlet is stable for dt < 2 / omega_max")
    for s in args.sets:
        ps = get_parameter_set(s, {"N": args.N})
        w = []
        for rate in args.rates:
            for seed in args.seeds:
                out = run_dir(root, s, rate, ref_dt, seed) / "run.h5"
                if _complete(out):
                    with open_run(out) as run:
                        w.append(fastest_mode(run.frame(-1), ps.k_n, ps.k_t))
        if not w:
            continue
        pair = math.sqrt(ps.k_t * 6 / ps.masses[0])  # two small disks, tangential + spin
        terms = ", ".join(f"{k} {v:.4g}" for k, v in ps.dt_bounds().items())
        print(f"set {s}: omega_max {min(w):.3f}-{max(w):.3f} over {len(w)} frames (a pair of "
              f"small disks, tangential mode: {pair:.3f}) -> dt < {2 / max(w):.3f}; "
              f"jamflow's bound {ps.dt_max:.4g} ({terms})")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=Path("benchmarks/out/dt_convergence"))
    ap.add_argument("--sets", nargs="+", default=["I", "III"])
    ap.add_argument("--N", type=int, default=1024)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--rates", type=float, nargs="+", default=[2e-3, 5e-4])
    ap.add_argument("--dts", type=float, nargs="+",
                    default=[0.002, 0.005, 0.01, 0.02, 0.04, 0.08],
                    help="time steps; those above a set's stability bound are left out")
    ap.add_argument("--up-to-bound", action=argparse.BooleanOptionalAction, default=True,
                    help="also run each set at its stability bound (default yes)")
    ap.add_argument("--strain-max", type=float, default=0.5)
    ap.add_argument("--frame-interval", type=float, default=0.01)
    ap.add_argument("--strain-min", type=float, default=0.05,
                    help="strain means over frames beyond this strain (default 0.05)")
    ap.add_argument("--report", action="store_true", help="only print the tables")
    ap.add_argument("--modes", action="store_true", help="only the fastest linear mode")
    args = ap.parse_args(argv)
    if args.modes:
        return modes(args, args.root)
    if not args.report:
        simulate_all(args, args.root)
    return report(args, args.root)


if __name__ == "__main__":
    sys.exit(main())
