"""Weighted least squares of free settings against targets, and what the optimum says about
them: the covariance from the Jacobian, confidence intervals, correlations, and the directions
the targets cannot pin down (singular values of the range-scaled Jacobian).

The model is a function of a batch of settings, `model(X)` with X of shape (k, n), returning the
predicted target values, shape (k, m), NaN where one could not be computed; so the n + 1 runs of
a finite-difference Jacobian go to the executor together. Any function will do: the drill
(`drill.DrillModel`) or an analytic stand-in (the tests).

Statistics (linearised at the optimum x*, J = d r / d x with r = (model - target) / tolerance):
- J from central differences at x* (one-sided at a bound); a setting whose forward and backward
  derivatives disagree is reported as a kink (a change of regime): no interval holds there.
- scaled Jacobian J_s = J diag(hi - lo): each setting in units of its range. Its SVD
  J_s = U S V^T gives, per direction v_k, how far one may move along it (in ranges) before the
  weighted sum of squares rises by 1: sigma_k = c / s_k. A direction whose sigma_k exceeds
  IDENTIFIABLE_LIMIT (a quarter of the range: its 95 % interval, +- 1.96 sigma_k, is then wider
  than the range) is reported as not identifiable; s_k = 0 (a setting the targets do not see, or
  two that act only together) is the extreme case.
- covariance C = D V diag(c^2 / s_k^2) V^T D with D = diag(hi - lo), c^2 = max(1, chi^2 / dof):
  the tolerances are read as the targets' standard deviations, and where the model misses by more
  than they allow (chi^2 / dof > 1) the intervals are widened by that factor (as curve fitting
  does when the weights are only relative). 95 % intervals x* +- 1.96 sqrt(C_ii)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ParameterError

KINK = 0.25  # one-sided derivatives differing by more than this share: the model is not smooth there
KINK_EFFECT = 0.1  # ... and by more than a tenth of a tolerance over the step (not the simulator's scatter)
FAILED = 1e3  # the weighted residual of a target the model could not compute at a trial point
IDENTIFIABLE_LIMIT = 0.25  # ranges: the largest 1-sigma along a direction still called identifiable
AT_BOUND = 0.02  # share of the range: a fitted value this near a bound is reported as pressing against it
Z95 = 1.959963984540054  # two-sided 95 % of the normal distribution
DIFF_STEP = 1e-2  # finite-difference step, relative to the setting: well above the simulator's own scatter (rig/calibrate.py)

Model = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Parameter:
    """A free setting: SI bounds and start value."""

    name: str
    lo: float
    hi: float
    start: float


@dataclass
class Fit:
    names: list[str]
    x: np.ndarray  # fitted values
    start: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    target: np.ndarray  # every target (fitted and checks)
    tolerance: np.ndarray
    fitted: np.ndarray  # bool: which targets were fitted
    predicted_start: np.ndarray
    predicted: np.ndarray
    jacobian: np.ndarray  # d r / d x of the fitted targets at x (weighted: tolerances per SI unit)
    chi2_start: float
    chi2: float
    dof: int
    scale: float  # c: the intervals' widening, sqrt(max(1, chi2/dof))
    sigma: np.ndarray  # standard uncertainty of each fitted value (inf where not identifiable)
    covariance: np.ndarray
    correlation: np.ndarray
    singular_values: np.ndarray  # of the range-scaled Jacobian, largest first
    directions: np.ndarray  # rows: the unit directions v_k (in ranges), same order
    direction_sigma: np.ndarray  # c / s_k, in ranges
    kinks: list[str]  # settings in which the model is not smooth at x (one-sided derivatives differ)
    evaluations: int  # model points evaluated (each a batch row)
    iterations: int
    success: bool
    message: str
    problems: list[str] = field(default_factory=list)

    @property
    def residual_start(self) -> np.ndarray:
        return (self.predicted_start - self.target) / self.tolerance

    @property
    def residual(self) -> np.ndarray:
        return (self.predicted - self.target) / self.tolerance

    @property
    def ci95(self) -> tuple[np.ndarray, np.ndarray]:
        return self.x - Z95 * self.sigma, self.x + Z95 * self.sigma

    @property
    def non_identifiable(self) -> list[int]:
        """Indices of the directions (rows of `directions`) the targets cannot pin down."""
        return [k for k, s in enumerate(self.direction_sigma) if not s <= IDENTIFIABLE_LIMIT]

    def describe_direction(self, k: int, names: list[str] | None = None) -> str:
        """'+0.71 a - 0.70 b' (components below 0.05 left out), in ranges."""
        names = names or self.names
        v = self.directions[k]
        v = v if v[np.argmax(np.abs(v))] > 0 else -v
        terms = [f"{'-' if c < 0 else '+'} {abs(c):.2f} {n}" for c, n in zip(v, names) if abs(c) >= 0.05]
        text = " ".join(terms)
        return text[2:] if text.startswith("+ ") else text

    def at_bound(self) -> list[str]:
        """Settings the fit pushes against a bound (within AT_BOUND of the range: the trust-region
        iterates stay strictly inside the bounds and only approach them)."""
        span = self.hi - self.lo
        return [n for n, x, lo, hi, s in zip(self.names, self.x, self.lo, self.hi, span)
                if min(x - lo, hi - x) <= AT_BOUND * s]


class _Cached:
    """The model with every evaluated point remembered (least squares asks for the residuals and
    then the Jacobian at the same point)."""

    def __init__(self, model: Model, m: int):
        self.model = model
        self.m = m
        self.memory: dict[bytes, np.ndarray] = {}
        self.evaluations = 0

    def __call__(self, X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        todo = [i for i, x in enumerate(X) if x.tobytes() not in self.memory]
        if todo:
            Y = np.asarray(self.model(X[todo]), dtype=float).reshape(len(todo), self.m)
            self.evaluations += len(todo)
            for i, y in zip(todo, Y):
                self.memory[X[i].tobytes()] = y
        return np.array([self.memory[x.tobytes()] for x in X])


def steps(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, diff_step: float = DIFF_STEP) -> np.ndarray:
    """Forward-difference steps: diff_step of the value (of the range for a value near zero),
    backwards where a forward step would leave the bounds."""
    span = hi - lo
    h = diff_step * np.maximum(np.abs(x), 0.1 * span)
    return np.where(x + h > hi, -h, h)


def jacobian_of(model: Model, x: np.ndarray, lo, hi, diff_step: float = DIFF_STEP) -> tuple[np.ndarray, np.ndarray]:
    """(y(x), dy/dx) by forward differences, in one batch of n + 1 points."""
    h = steps(x, lo, hi, diff_step)
    X = np.vstack([x, x + np.diag(h)])
    Y = model(X)
    return Y[0], (Y[1:] - Y[0]).T / h


def two_sided(model: Model, weighted: Callable[[np.ndarray], np.ndarray], x: np.ndarray, lo, hi,
              diff_step: float = DIFF_STEP) -> tuple[np.ndarray, list[int]]:
    """The Jacobian of the weighted residuals at x from central differences (forward or backward
    alone where a bound is nearer than the step), all 2n + 1 points in one batch; and the indices of
    the settings in which the two one-sided derivatives disagree (by more than KINK of the larger
    and KINK_EFFECT tolerances over the step): there the model has a kink or a jump, and no
    linearisation describes it."""
    n = len(x)
    h = np.abs(steps(x, lo, hi, diff_step))
    up = x + h <= hi
    down = x - h >= lo
    X = np.vstack([x, x + np.diag(h), x - np.diag(h)])
    X[1:n + 1][~up] = x  # not evaluated beyond a bound (the cached base point instead)
    X[n + 1:][~down] = x
    R = np.array([weighted(y) for y in model(X)])
    r0 = R[0]
    J = np.zeros((len(r0), n))
    kinks = []
    for i in range(n):
        fwd = (R[1 + i] - r0) / h[i] if up[i] else None
        bwd = (r0 - R[1 + n + i]) / h[i] if down[i] else None
        if fwd is not None and bwd is not None:
            J[:, i] = (fwd + bwd) / 2
            gap = np.linalg.norm(fwd - bwd)
            if gap > KINK * max(np.linalg.norm(fwd), np.linalg.norm(bwd)) and gap * h[i] > KINK_EFFECT:
                kinks.append(i)
        else:
            J[:, i] = fwd if fwd is not None else bwd
    return J, kinks


def fit(model: Model, parameters: list[Parameter], target, tolerance, fitted=None, labels: list[str] | None = None,
        max_iterations: int = 30, diff_step: float = DIFF_STEP, start=None) -> Fit:
    """Fits the parameters so that model(x) matches `target` within `tolerance` (only the entries
    where `fitted` is true; the others are reported), from each parameter's start value or from
    `start` (a global search's best); the residuals "before" are those at the start values. Raises ParameterError when a fitted target
    cannot be computed at the start. Ctrl-C (KeyboardInterrupt) passes through."""
    from scipy.optimize import least_squares

    if not parameters:
        raise ParameterError("--free", None, "give at least one setting to fit, NAME=LO:HI")
    target = np.asarray(target, dtype=float)
    tolerance = np.asarray(tolerance, dtype=float)
    m = len(target)
    fitted = np.ones(m, bool) if fitted is None else np.asarray(fitted, bool)
    if m == 0 or not fitted.any():
        raise ParameterError("targets", None, "there is no target to fit")
    if max_iterations < 1:
        raise ParameterError("--max-iterations", max_iterations, "must be at least 1")
    labels = labels or [f"target {i}" for i in range(m)]
    names = [p.name for p in parameters]
    lo = np.array([p.lo for p in parameters], float)
    hi = np.array([p.hi for p in parameters], float)
    x0 = np.array([p.start for p in parameters], float)  # the base values: the residuals "before"
    begin = x0 if start is None else np.clip(np.asarray(start, float), lo, hi)  # where the local search begins
    cached = _Cached(model, m)
    y0 = cached(x0)[0]
    missing = [labels[i] for i in np.flatnonzero(fitted & ~np.isfinite(y0))]
    if missing:
        raise ParameterError("targets", missing[0], "the model cannot compute this target at the start values"
                             + (f" (nor {len(missing) - 1} more)" if len(missing) > 1 else ""))

    def weighted(y):
        r = (y[fitted] - target[fitted]) / tolerance[fitted]
        return np.where(np.isfinite(r), r, FAILED)

    def fun(x):
        return weighted(cached(x)[0])

    def jac(x):
        _, J = jacobian_of(cached, x, lo, hi, diff_step)
        J = J[fitted] / tolerance[fitted, None]
        return np.where(np.isfinite(J), J, 0.0)

    n = len(parameters)
    sol = least_squares(fun, begin, jac=jac, bounds=(lo, hi), x_scale=hi - lo, method="trf", max_nfev=max_iterations,
                        ftol=1e-4, xtol=1e-4, gtol=1e-6)
    x = sol.x
    y = cached(x)[0]
    J, kinks = two_sided(cached, weighted, x, lo, hi, diff_step)
    kinks = [names[i] for i in kinks]
    r = weighted(y)
    r0 = weighted(y0)
    dof = int(fitted.sum()) - n
    chi2 = float(r @ r)
    scale = float(np.sqrt(max(1.0, chi2 / dof))) if dof > 0 else 1.0
    span = hi - lo
    _, s, vt = np.linalg.svd(J * span, full_matrices=False)
    s_full = np.zeros(n)
    s_full[: len(s)] = s
    if len(s) < n:  # fewer fitted targets than settings: the rest of the directions are unseen
        vt = np.linalg.svd(J * span)[2]
    zero = s_full <= max(s_full.max(initial=0.0), 1e-300) * 1e-10
    with np.errstate(divide="ignore"):
        dsig = np.where(zero, np.inf, scale / np.where(zero, 1.0, s_full))
    finite = ~zero
    cov_scaled = (vt[finite].T * (scale / s_full[finite]) ** 2) @ vt[finite]
    cov = cov_scaled * np.outer(span, span)
    sigma = np.sqrt(np.clip(np.diag(cov), 0, None))
    unseen = (np.abs(vt[zero]) > 1e-6).any(axis=0) if zero.any() else np.zeros(n, bool)
    sigma = np.where(unseen, np.inf, sigma)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sigma, sigma)
    corr[unseen, :] = np.nan
    corr[:, unseen] = np.nan
    np.fill_diagonal(corr, 1.0)
    problems = []
    if (r >= FAILED).any():
        problems.append("the model could not compute some targets at the fitted values")
    if sol.status == 0:
        problems.append(f"stopped after {max_iterations} iterations before converging")
    for k in kinks:
        problems.append(f"the model is not smooth in {k} at the fitted values (its one-sided derivatives differ: a change "
                        "of regime, e.g. secondary impacts appearing); the linearised uncertainty of it does not hold there")
    out = Fit(names, x, x0, lo, hi, target, tolerance, fitted, y0, y, J, float(r0 @ r0), chi2, dof, scale, sigma, cov, corr,
              s_full, vt, dsig, kinks, cached.evaluations, int(sol.nfev), bool(sol.status > 0), str(sol.message), problems)
    for k in out.non_identifiable:
        out.problems.append(f"not identifiable: {out.describe_direction(k)} (1 sigma along it "
                            f"{'infinite' if not np.isfinite(dsig[k]) else f'{dsig[k]:.2g} of the ranges'})")
    return out


def global_start(model: Model, parameters: list[Parameter], target, tolerance, fitted=None, popsize: int = 6,
                 maxiter: int = 10, seed: int = 0, progress: bool = False) -> np.ndarray:
    """The best point of the project's differential evolution (studies.optimize) on the weighted
    sum of squares: a start for `fit` when the local fit could end in a poor local minimum. Each
    generation is one batch of the model."""
    from ..studies.optimize import Variable, optimize

    target = np.asarray(target, float)
    tolerance = np.asarray(tolerance, float)
    fitted = np.ones(len(target), bool) if fitted is None else np.asarray(fitted, bool)

    def cost(y):
        r = (y[fitted] - target[fitted]) / tolerance[fitted]
        return float(np.sum(np.where(np.isfinite(r), r, FAILED) ** 2))

    class Batch:
        """Differential evolution's `workers`: one generation, one call of the batch model."""

        def map(self, fn, xs, lost=None):
            return [cost(y) for y in model(np.array(list(xs), float))]

    variables = [Variable(p.name, p.lo, p.hi) for p in parameters]
    res = optimize(None, variables, executor=Batch(), objective=cost, popsize=popsize, maxiter=maxiter, seed=seed,
                   progress=progress)
    return np.array([res.best[p.name] for p in parameters])
