#!/usr/bin/env python3
"""The robust Pareto search of studies/pareto.toml with pymoo's NSGA-II and a numpy objective.

Design variables and bounds from [design] (thickness, density, contact area, plate mass); objectives
from [[objective]] (as shipped: p95 over the occupants of the peak apparent mass, mean SEAT under EM6
with Wk, foam mass = density x thickness x contact area); constraint: the share of occupants with
pre_strain <= max_pre_strain and static deflection <= max_static_deflection_m (and no numerical
failure) must be >= min_feasible_share, given to pymoo as G = min_feasible_share - share <= 0 (seatopt's
violation max(0, that)). Every design sees the same occupants (common random numbers): they are
drawn once, from the study's seed, by montecarlo_numpy.sample_population. Each generation's designs
x occupants are evaluated together by montecarlo_numpy.Evaluator in chunks (default 4096 samples).

NSGA-II settings chosen to match seatopt's defaults (src/study/nsga2.rs): SBX with crossover
probability 0.9, eta_c 15, each variable crossed with probability 0.5; polynomial mutation with
eta_m 20 applied to every offspring, each variable with probability 1/number of variables.

Usage:  python3 benches/pareto_pymoo.py [--pop 100] [--gen 100] [--occupants 200]
                                        [--ref 300,1.2,1.2] [--out /tmp/seatopt-bench/pareto_pymoo]
Prints seconds, evaluations, final hypervolume of the feasible non-dominated set at the reference
point (pymoo's HV indicator, in the objectives' own units), and writes the front (and the
per-generation hypervolume) to CSV.
"""
import time

T_PROCESS = time.perf_counter()

import argparse  # noqa: E402
import csv  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402
from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: E402
from pymoo.core.callback import Callback  # noqa: E402
from pymoo.core.problem import Problem  # noqa: E402
from pymoo.indicators.hv import HV  # noqa: E402
from pymoo.operators.crossover.sbx import SBX  # noqa: E402
from pymoo.operators.mutation.pm import PM  # noqa: E402
from pymoo.optimize import minimize  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import montecarlo_numpy as mc  # noqa: E402

VARIABLES = ["thickness_m", "density_kg_per_m3", "contact_area_m2", "plate_mass_kg"]
FAILED_VIOLATION = 1e30


def row_statistic(values, name):
    """A statistic of each row of `values` (designs x occupants) over its finite entries, with
    seatopt's definitions (sd with n - 1; quantiles by nearest rank ceil(p n))."""
    finite = np.isfinite(values)
    n = finite.sum(1)
    with np.errstate(invalid="ignore", divide="ignore"):
        if name == "mean":
            return np.where(n > 0, np.where(finite, values, 0.0).sum(1) / np.maximum(n, 1), np.nan)
        if name == "sd":
            mean = np.where(finite, values, 0.0).sum(1) / np.maximum(n, 1)
            ss = np.where(finite, (values - mean[:, None]) ** 2, 0.0).sum(1)
            return np.where(n > 1, np.sqrt(ss / np.maximum(n - 1, 1)), np.nan)
        if name in ("max", "min"):
            fill = -np.inf if name == "max" else np.inf
            r = (np.max if name == "max" else np.min)(np.where(finite, values, fill), axis=1)
            return np.where(n > 0, r, np.nan)
        p = {"p5": 0.05, "p50": 0.5, "p95": 0.95}[name]
        s = np.sort(np.where(finite, values, np.inf), axis=1)  # non-finite last
        rank = np.clip(np.ceil(p * n).astype(int), 1, np.maximum(n, 1))
        return np.where(n > 0, s[np.arange(len(s)), rank - 1], np.nan)


class RobustSeat(Problem):
    def __init__(self, study, occupants, chunk):
        raw = study.raw
        self.study = study
        self.ev = mc.Evaluator(study, study.excitation())
        self.occ = occupants
        self.n_occ = len(occupants["body_mass_kg"])
        self.chunk = chunk
        self.objectives = []
        for o in raw["objective"]:
            q = o["quantity"]
            st = o.get("statistic", "mean") if q != "foam_mass_kg" else None
            sign = -1.0 if o.get("sense", "minimise") == "maximise" else 1.0
            self.objectives.append((q, st, sign))
        self.min_share = float(raw.get("constraints", {}).get("min_feasible_share", 0.0))
        bounds = raw["design"]
        fixed = {"thickness_m": study.thickness_m, "density_kg_per_m3": study.density,
                 "contact_area_m2": study.contact_area_m2, "plate_mass_kg": study.plate_mass_kg}
        self.searched = [v for v in VARIABLES if isinstance(bounds.get(v), dict)]
        self.fixed = {v: fixed[v] for v in VARIABLES if v not in self.searched}
        xl = [bounds[v]["min"] for v in self.searched]
        xu = [bounds[v]["max"] for v in self.searched]
        super().__init__(n_var=len(xl), n_obj=len(self.objectives), n_ieq_constr=1, xl=np.array(xl),
                         xu=np.array(xu))
        self.evaluations = 0
        self.eval_seconds = 0.0

    def designs(self, X):
        d = {v: X[:, i] for i, v in enumerate(self.searched)}
        for v, val in self.fixed.items():
            d[v] = np.full(len(X), val)
        return d

    def evaluate_designs(self, X):
        """(objectives P x m in the search's sense, feasible share P, natural objectives P x m)."""
        t0 = time.perf_counter()
        P, n = len(X), self.n_occ
        d = self.designs(X)
        total = P * n
        names = {q for q, _, _ in self.objectives if q != "foam_mass_kg"}
        vals = {q: np.empty(total) for q in names}
        status = np.empty(total, np.int8)
        for start in range(0, total, self.chunk):
            stop = min(start + self.chunk, total)
            j = np.arange(start, stop)
            occ_i, des_i = j % n, j // n
            occ = {k: v[occ_i] for k, v in self.occ.items()}
            out = self.ev.evaluate(occ, d["thickness_m"][des_i], d["density_kg_per_m3"][des_i],
                                   d["contact_area_m2"][des_i], d["plate_mass_kg"][des_i])
            for q in names:
                vals[q][start:stop] = out[q]
            status[start:stop] = out["status"]
        share = (status.reshape(P, n) == mc.OK).mean(1)
        natural = np.empty((P, len(self.objectives)))
        for c, (q, st, _) in enumerate(self.objectives):
            if q == "foam_mass_kg":
                natural[:, c] = d["density_kg_per_m3"] * d["thickness_m"] * d["contact_area_m2"]
            else:
                natural[:, c] = row_statistic(vals[q].reshape(P, n), st)
        signs = np.array([s for _, _, s in self.objectives])
        self.evaluations += P
        self.eval_seconds += time.perf_counter() - t0
        return natural * signs, share, natural

    def _evaluate(self, X, out, *args, **kwargs):
        F, share, _ = self.evaluate_designs(np.atleast_2d(X))
        failed = ~np.isfinite(F).all(1)
        G = self.min_share - share
        F[failed] = 0.0  # as seatopt's Evaluation::failed: objectives 0, violation f64::MAX
        G[failed] = FAILED_VIOLATION
        out["F"] = F
        out["G"] = G[:, None]


def feasible_front(F, G):
    """Non-dominated feasible points of F."""
    ok = (G.ravel() <= 0) & np.isfinite(F).all(1)
    F = F[ok]
    keep = np.ones(len(F), bool)
    for i in range(len(F)):
        if keep[i]:
            dom = np.all(F[i] <= F, 1) & np.any(F[i] < F, 1)
            keep &= ~dom
    return np.flatnonzero(ok)[keep]


class History(Callback):
    def __init__(self, hv, t0):
        super().__init__()
        self.hv, self.t0, self.rows = hv, t0, []

    def notify(self, algorithm):
        pop = algorithm.pop
        F, G = pop.get("F"), pop.get("G")
        front = feasible_front(F, G)
        hv = float(self.hv(F[front])) if len(front) else 0.0
        self.rows.append((algorithm.n_gen, algorithm.evaluator.n_eval, float((G.ravel() <= 0).mean()), len(front),
                          hv, time.perf_counter() - self.t0))


def check_front(problem, path):
    """Evaluate seatopt's front designs here and compare the objectives and feasible shares. Returns
    whether they agree: quantiles to 2e-4 relative (seatopt's are streamed with a relative-error
    sketch of 1e-4), the other objectives to 1e-9, the feasible shares exactly."""
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    X = np.column_stack([t.column(v).to_numpy() for v in problem.searched])
    _, share, natural = problem.evaluate_designs(X)
    names = [(q if q == "foam_mass_kg" else f"{q}_{st}") for q, st, _ in problem.objectives]
    print(f"{len(X)} designs of {path} evaluated on {problem.n_occ} occupants")
    ok = len(X) > 0
    for (_, st, _), c, nm in zip(problem.objectives, range(len(names)), names):
        ref = t.column(nm).to_numpy()
        rel = np.abs(natural[:, c] - ref) / np.abs(ref)
        tol = 2e-4 if st in ("p5", "p50", "p95") else 1e-9
        ok &= bool(rel.max() <= tol)
        print(f"  {nm:30s} max |rel diff| {rel.max():.2e}  median {np.median(rel):.2e}"
              + ("" if rel.max() <= tol else f"  DIFFERS (> {tol:g})"))
    ref = t.column("feasible_share").to_numpy()
    ok &= bool(np.abs(share - ref).max() <= 1e-12)
    print(f"  {'feasible_share':30s} max |diff| {np.abs(share - ref).max():.2e}")
    return ok


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--study", default=os.path.join(os.path.dirname(here), "studies", "pareto.toml"))
    ap.add_argument("--pop", type=int, default=100, help="population size (default 100)")
    ap.add_argument("--gen", type=int, default=100, help="generations, the initial population being the first")
    ap.add_argument("--occupants", type=int, default=None, help="occupants per design (default: the study's size)")
    ap.add_argument("--ref", default="300,1.2,1.2",
                    help="hypervolume reference point, in the objectives' units and search sense")
    ap.add_argument("--seed", type=int, default=None, help="seed of occupants and NSGA-II (default: the study's)")
    ap.add_argument("--chunk", type=int, default=4096)
    ap.add_argument("--out", default="/tmp/seatopt-bench/pareto_pymoo")
    ap.add_argument("--occupants-from", default=None,
                    help="take the occupants from a seatopt samples.parquet (its first N rows) instead of drawing")
    ap.add_argument("--check-front", default=None,
                    help="model check, no search: evaluate the designs of a seatopt front.parquet and compare")
    ap.add_argument("--strict", action="store_true",
                    help="with --check-front: exit 1 unless the objectives agree with seatopt's")
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    study = mc.Study.load(args.study)
    seed = study.seed if args.seed is None else args.seed
    n_occ = args.occupants or study.size
    if args.occupants_from:
        import pyarrow.parquet as pq

        t = pq.read_table(args.occupants_from)
        occupants = {nm: t.column(nm).to_numpy()[:n_occ] for nm, _ in study.inputs}
    else:
        rng = np.random.default_rng(seed)
        occupants = mc.sample_population(study, rng.standard_normal((n_occ, mc.n_random(study))))
    problem = RobustSeat(study, occupants, args.chunk)
    if args.check_front:
        if not check_front(problem, args.check_front) and args.strict:
            raise SystemExit("--check-front --strict: the peer and seatopt disagree (above)")
        return
    ref = np.array([float(v) for v in args.ref.split(",")])
    if len(ref) != problem.n_obj:
        raise SystemExit(f"--ref needs {problem.n_obj} coordinates")
    hv = HV(ref_point=ref)
    assert abs(HV(ref_point=np.array([1.0, 2.0, 3.0]))(np.zeros((1, 3))) - 6.0) < 1e-12  # units check

    algorithm = NSGA2(pop_size=args.pop, crossover=SBX(prob=0.9, eta=15, prob_var=0.5),
                      mutation=PM(prob=1.0, eta=20), eliminate_duplicates=False)
    history = History(hv, t_start)
    t_opt = time.perf_counter()
    res = minimize(problem, algorithm, ("n_gen", args.gen), seed=seed, callback=history, verbose=False)
    t_end = time.perf_counter()

    pop = res.pop
    F, G, X = pop.get("F"), pop.get("G"), pop.get("X")
    front = feasible_front(F, G)
    final_hv = float(hv(F[front])) if len(front) else 0.0
    evaluations = res.algorithm.evaluator.n_eval
    os.makedirs(args.out, exist_ok=True)
    names = [(q if q == "foam_mass_kg" else f"{q}_{st}") for q, st, _ in problem.objectives]
    signs = np.array([sg for _, _, sg in problem.objectives])
    natural = F[front] * signs
    share = problem.min_share - G[front].ravel()
    order = np.argsort(natural[:, 0]) if len(front) else []
    with open(os.path.join(args.out, "front.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(problem.searched + names + ["feasible_share"])
        for i in order:
            w.writerow([repr(float(v)) for v in X[front][i]] + [repr(float(v)) for v in natural[i]]
                       + [repr(float(share[i]))])
    with open(os.path.join(args.out, "generations.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["generation", "evaluations", "feasible_share", "front_size", "hypervolume", "seconds"])
        w.writerows(history.rows)

    seconds = t_end - t_start
    per_eval = problem.eval_seconds / max(problem.evaluations, 1)
    print(f"pymoo NSGA-II, numpy {np.__version__}; study {os.path.basename(args.study)}; "
          f"{args.pop} designs x {args.gen} generations x {n_occ} occupants x {len(study.grid_hz)} frequencies "
          f"(+ {len(problem.ev.ex.nodes_hz)} quadrature nodes)")
    print(f"seconds       {seconds:.2f}   (set-up {t_opt - t_start:.2f}, objective {problem.eval_seconds:.2f}, "
          f"NSGA-II and the rest {t_end - t_opt - problem.eval_seconds:.2f}; with imports "
          f"{t_end - T_PROCESS:.2f})")
    print(f"evaluations   {evaluations}   ({per_eval * 1e3:.2f} ms per design = {n_occ} occupants; "
          f"{n_occ * problem.evaluations / problem.eval_seconds:.0f} samples/s)")
    print(f"hypervolume   {final_hv:.6g}   at reference point {tuple(ref.tolist())} "
          f"({len(front)} feasible non-dominated of {len(F)})")
    if len(front):
        lo, hi = natural.min(0), natural.max(0)
        for c, nm in enumerate(names):
            print(f"  {nm:30s} {lo[c]:10.5g} .. {hi[c]:10.5g}")
    print(f"written: {args.out}/front.csv, {args.out}/generations.csv")
    target = 100 * 100
    if evaluations < target:
        print(f"extrapolated to 100 x 100 = {target} evaluations: about {seconds / evaluations * target:.0f} s "
              f"(linear in evaluations)")


if __name__ == "__main__":
    main(sys.argv[1:])
