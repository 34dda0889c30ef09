"""The paper's synthetic MIQP benchmark (eqs. synth_objective, synth_constraints): seeded generator, CQM, brute force.

The instance is

    min  sum_i c_i x_i + sum_{i<j} Q_ij x_i x_j + p (s1 + s2)
    s.t. L <= sum_i x_i <= U
         T1 - (sum_i w_i x_i)^2       <= s1
         T2 - sum_{i<j} R_ij x_i x_j  <= s2,        x binary, s1, s2 >= 0 (real)

How it is generated (all from ``numpy.random.default_rng(seed)``):

* **Size.** The parameter is ``n_quadratic``, the number of nonzero ``Q_ij`` in the
  objective (the paper's "number of quadratic terms": 1,194 / 1,316 / 1,867). ``n`` is the
  smallest number of binaries with ``n (n-1) / 2 >= n_quadratic`` (50 / 52 / 62 binaries
  for the paper's three sizes, the sizes of SPEC "Measured facts") and the ``Q`` pairs are
  a uniform sample without replacement of that many of the ``n (n-1) / 2`` pairs, so the
  count is exact. Passing ``n`` gives a sparser ``Q`` on more binaries.
* **Coefficients.** ``c_i ~ U(-1, 0.25)`` and ``Q_ij ~ U(-1, 1)`` (indefinite, hence a
  nonconvex MIQP), both times ``scale``; ``w_i ~ U(0.5, 1.5)``; ``R_ij ~ U(0, 1)`` on a
  random ``r_density`` share of all pairs. Every coefficient is rounded to 4 decimals so
  the instance written to JSON is exactly the one solved.
* **Binding constraints.** ``x0`` is the best of a seeded multi-start 1-flip descent on
  the objective without the two quadratic constraints (cardinality kept). ``w`` and ``R``
  are rescaled so ``w.x0 = 1`` and ``x0' R x0 = 1``, and ``T1 = (1 + bind)^2``,
  ``T2 = 1 + bind`` (``bind = 0.2``): the unconstrained descent point violates both, so
  the solvers must trade objective for constraint satisfaction. The slack penalty is
  ``p = penalty_ratio * |f(x0)|`` per unit of slack (``penalty_ratio = 1``): large enough
  that violating by the full 20 % costs about a third of the objective, small enough that
  a partial violation can pay (the constraints are soft, as in the paper).
  ``tests/test_synthetic.py`` checks by brute force that dropping either constraint
  changes the optimum.
* **Scale.** ``scale = 5`` puts the proven optimum of the three paper-sized instances
  (seed 0) near the paper's -224 / -208 / -237 (see ``docs/benchmarks.md`` for ours);
  the paper does not publish its distributions, so the instances are analogues, not copies.
* **Cardinality.** ``L = round(0.2 n)``, ``U = round(0.6 n)``.

With optimal slacks ``s_k = max(0, T_k - g_k(x))`` the MIQP objective of a binary ``x``
is :meth:`SyntheticInstance.objective`; the CQM's energy of ``(x, s)`` equals it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import numpy.typing as npt

from arctic_core._types import FloatArray, IntArray
from arctic_core.errors import InvalidInputError

#: The paper's three sizes (Table solver_perf) and its reported best objectives.
PAPER_SIZES = (1194, 1316, 1867)
PAPER_BEST = {1194: -224.0030, 1316: -208.6590, 1867: -237.3735}
#: Largest n brute force accepts (2^n assignments, chunked).
BRUTE_FORCE_MAX_N = 22


@dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
class SyntheticSpec:
    """Parameters of one synthetic instance (hashable)."""

    n_quadratic: int
    seed: int = 0
    n: int | None = None
    r_density: float = 0.5
    bind: float = 0.2
    penalty_ratio: float = 1.0
    scale: float = 5.0

    def __post_init__(self) -> None:
        if isinstance(self.n_quadratic, bool) or not isinstance(self.n_quadratic, int) or self.n_quadratic < 1:
            msg = f"`n_quadratic` must be a positive integer, got {self.n_quadratic!r}"
            raise InvalidInputError(msg)
        if self.n is not None and (self.n < 3 or self.n * (self.n - 1) // 2 < self.n_quadratic):
            msg = f"`n`={self.n} binaries hold at most n(n-1)/2 pairs, fewer than `n_quadratic`={self.n_quadratic}"
            raise InvalidInputError(msg)
        if not 0 < self.r_density <= 1:
            msg = f"`r_density` must be in (0, 1], got {self.r_density!r}"
            raise InvalidInputError(msg)
        if not self.bind > 0 or not self.penalty_ratio > 0 or not self.scale > 0:
            msg = "`bind`, `penalty_ratio` and `scale` must be > 0"
            raise InvalidInputError(msg)

    @property
    def n_binaries(self) -> int:
        """Number of binaries: ``n`` or the smallest with n(n-1)/2 >= n_quadratic."""
        return self.n if self.n is not None else binaries_for_terms(self.n_quadratic)


def binaries_for_terms(n_quadratic: int) -> int:
    """Smallest n (>= 3) with n (n - 1) / 2 >= n_quadratic."""
    n = max(3, math.ceil((1 + math.sqrt(1 + 8 * n_quadratic)) / 2))
    while (n - 1) * (n - 2) // 2 >= n_quadratic and n > 3:
        n -= 1
    return n


@dataclasses.dataclass(frozen=True, eq=False)
class SyntheticInstance:
    """One generated instance: dense upper-triangular ``Q`` and ``R`` (zeros where no term)."""

    spec: SyntheticSpec
    c: FloatArray
    Q: FloatArray  # (n, n), strictly upper triangular
    w: FloatArray
    R: FloatArray  # (n, n), strictly upper triangular, >= 0
    L: int
    U: int
    T1: float
    T2: float
    slack_penalty: float
    x0: IntArray  # the unconstrained descent point T1/T2 were set from

    @property
    def n(self) -> int:
        """Number of binaries."""
        return len(self.c)

    @property
    def n_quadratic(self) -> int:
        """Nonzero x_i x_j terms of the objective (the paper's count)."""
        return int(np.count_nonzero(self.Q))

    def size(self) -> dict[str, int]:
        """Variables, constraints and quadratic terms (objective and each constraint)."""
        n = self.n
        return {
            "binaries": n,
            "reals": 2,
            "variables": n + 2,
            "constraints": 4,
            "quadratic_terms": self.n_quadratic,
            "c1_quadratic_terms": int(np.count_nonzero(np.triu(np.outer(self.w, self.w), 1))),
            "c2_quadratic_terms": int(np.count_nonzero(self.R)),
        }

    def g1(self, x: npt.ArrayLike) -> FloatArray:
        """(w . x)^2 for one assignment or rows of assignments."""
        X = np.asarray(x, dtype=float)
        return (X @ self.w) ** 2

    def g2(self, x: npt.ArrayLike) -> FloatArray:
        """sum_{i<j} R_ij x_i x_j."""
        X = np.asarray(x, dtype=float)
        return np.einsum("...i,ij,...j->...", X, self.R, X)

    def base(self, x: npt.ArrayLike) -> FloatArray:
        """c.x + x' Q x (no slack terms)."""
        X = np.asarray(x, dtype=float)
        return X @ self.c + np.einsum("...i,ij,...j->...", X, self.Q, X)

    def slacks(self, x: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Optimal slacks max(0, T_k - g_k(x))."""
        return np.maximum(0.0, self.T1 - self.g1(x)), np.maximum(0.0, self.T2 - self.g2(x))

    def objective(self, x: npt.ArrayLike) -> FloatArray:
        """MIQP objective with optimal slacks (``inf`` where the cardinality bounds fail)."""
        X = np.asarray(x, dtype=float)
        s1, s2 = self.slacks(X)
        f = self.base(X) + self.slack_penalty * (s1 + s2)
        k = X.sum(axis=-1)
        return np.where((k >= self.L) & (k <= self.U), f, np.inf)

    def to_cqm(self) -> Any:
        """The instance as a ``dimod.ConstrainedQuadraticModel`` (labels ``x[i]``, ``s1``, ``s2``)."""
        import dimod

        n = self.n
        labels = [f"x[{i}]" for i in range(n)]
        obj = dimod.QuadraticModel()
        obj.add_variables_from("BINARY", labels)
        obj.add_linear_from(zip(labels, self.c.tolist(), strict=True))
        iu, ju = np.nonzero(self.Q)
        obj.add_quadratic_from((labels[i], labels[j], float(self.Q[i, j])) for i, j in zip(iu, ju, strict=True))
        obj.add_variable("REAL", "s1", lower_bound=0.0, upper_bound=self.T1)
        obj.add_variable("REAL", "s2", lower_bound=0.0, upper_bound=self.T2)
        obj.add_linear_from([("s1", self.slack_penalty), ("s2", self.slack_penalty)])
        cqm = dimod.ConstrainedQuadraticModel()
        cqm.set_objective(obj)
        card = dimod.QuadraticModel()
        card.add_variables_from("BINARY", labels)
        card.add_linear_from((lab, 1.0) for lab in labels)
        cqm.add_constraint_from_model(card, ">=", self.L, label="card_lo")
        cqm.add_constraint_from_model(card, "<=", self.U, label="card_hi")
        # c1: -(w.x)^2 - s1 <= -T1 ; binary x_i^2 = x_i, so the diagonal becomes linear
        c1 = dimod.QuadraticModel()
        c1.add_variables_from("BINARY", labels)
        c1.add_linear_from(zip(labels, (-(self.w**2)).tolist(), strict=True))
        W = np.triu(np.outer(self.w, self.w), 1)
        iw, jw = np.nonzero(W)
        c1.add_quadratic_from((labels[i], labels[j], -2.0 * float(W[i, j])) for i, j in zip(iw, jw, strict=True))
        c1.add_variable("REAL", "s1", lower_bound=0.0, upper_bound=self.T1)
        c1.add_linear("s1", -1.0)
        cqm.add_constraint_from_model(c1, "<=", -self.T1, label="c1")
        c2 = dimod.QuadraticModel()
        c2.add_variables_from("BINARY", labels)
        ir, jr = np.nonzero(self.R)
        c2.add_quadratic_from((labels[i], labels[j], -float(self.R[i, j])) for i, j in zip(ir, jr, strict=True))
        c2.add_variable("REAL", "s2", lower_bound=0.0, upper_bound=self.T2)
        c2.add_linear("s2", -1.0)
        cqm.add_constraint_from_model(c2, "<=", -self.T2, label="c2")
        return cqm

    def sample(self, x: npt.ArrayLike) -> dict[str, float]:
        """CQM sample of a binary assignment with its optimal slacks."""
        xv = np.asarray(x, dtype=float)
        s1, s2 = self.slacks(xv)
        out = {f"x[{i}]": float(v) for i, v in enumerate(xv)}
        out.update(s1=float(s1), s2=float(s2))
        return out

    def x_from_sample(self, sample: dict[Any, float]) -> IntArray:
        """Binary vector of a CQM sample."""
        return np.array([round(float(sample[f"x[{i}]"])) for i in range(self.n)], dtype=np.int64)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description (spec, sizes, bounds); the arrays are regenerated from the spec."""
        return {
            "spec": dataclasses.asdict(self.spec),
            "size": self.size(),
            "L": self.L,
            "U": self.U,
            "T1": self.T1,
            "T2": self.T2,
            "slack_penalty": self.slack_penalty,
            "x0_objective": float(self.objective(self.x0)),
        }


def make_instance(spec: SyntheticSpec) -> SyntheticInstance:
    """Generate the instance of ``spec`` (deterministic in ``spec.seed``)."""
    rng = np.random.default_rng(spec.seed)
    n = spec.n_binaries
    iu, ju = np.triu_indices(n, 1)
    n_pairs = len(iu)
    pick = rng.choice(n_pairs, size=spec.n_quadratic, replace=False)
    Q = np.zeros((n, n))
    Q[iu[pick], ju[pick]] = np.round(spec.scale * rng.uniform(-1.0, 1.0, size=spec.n_quadratic), 4)
    c = np.round(spec.scale * rng.uniform(-1.0, 0.25, size=n), 4)
    w_raw = rng.uniform(0.5, 1.5, size=n)
    r_pick = rng.random(n_pairs) < spec.r_density
    R_raw = np.zeros((n, n))
    R_raw[iu[r_pick], ju[r_pick]] = rng.uniform(0.0, 1.0, size=int(r_pick.sum()))
    L, U = max(1, round(0.2 * n)), max(1, round(0.6 * n))
    x0 = _descent(c, Q, L, U, rng, starts=8)
    w = np.round(w_raw / max(float(x0 @ w_raw), 1e-9), 4)
    R = np.round(R_raw / max(float(x0 @ R_raw @ x0), 1e-9), 4)
    f0 = float(x0 @ c + x0 @ Q @ x0)
    T1 = round((1.0 + spec.bind) ** 2 * float(x0 @ w) ** 2, 4)
    T2 = round((1.0 + spec.bind) * float(x0 @ R @ x0), 4)
    p = round(spec.penalty_ratio * max(abs(f0), 1.0), 4)
    return SyntheticInstance(
        spec=spec, c=c, Q=Q, w=w, R=R, L=L, U=U, T1=T1, T2=T2, slack_penalty=p, x0=x0.astype(np.int64)
    )


def _descent(c: FloatArray, Q: FloatArray, L: int, U: int, rng: np.random.Generator, *, starts: int) -> FloatArray:
    """Best of ``starts`` 1-flip steepest descents of c.x + x'Qx inside L <= sum x <= U."""
    n = len(c)
    S = Q + Q.T
    best, best_f = None, np.inf
    for _ in range(starts):
        k = int(rng.integers(L, U + 1))
        x = np.zeros(n)
        x[rng.choice(n, size=k, replace=False)] = 1.0
        for _ in range(10 * n):
            grad = c + S @ x  # gain of setting x_i = 1 (when 0); loss of removing when 1
            delta = np.where(x > 0.5, -grad, grad)
            k = x.sum()
            delta[(x < 0.5) & (k >= U)] = np.inf
            delta[(x > 0.5) & (k <= L)] = np.inf
            i = int(np.argmin(delta))
            if delta[i] >= -1e-12:
                break
            x[i] = 1.0 - x[i]
        f = float(x @ c + x @ Q @ x)
        if f < best_f:
            best, best_f = x.copy(), f
    if best is None:  # pragma: no cover - starts >= 1 always sets it
        raise InvalidInputError("`starts` must be >= 1")
    return best


def brute_force(inst: SyntheticInstance, *, drop: tuple[str, ...] = ()) -> tuple[float, IntArray]:
    """(optimum, x*) over all 2^n assignments; ``drop`` may name ``"c1"``/``"c2"`` to omit a constraint."""
    n = inst.n
    if n > BRUTE_FORCE_MAX_N:
        msg = f"brute force enumerates 2^n assignments; n={n} is above the cap {BRUTE_FORCE_MAX_N}"
        raise InvalidInputError(msg)
    best, best_x = np.inf, np.zeros(n, dtype=np.int64)
    chunk = 1 << min(n, 16)
    bits = np.arange(n, dtype=np.int64)
    for start in range(0, 1 << n, chunk):
        ids = np.arange(start, min(start + chunk, 1 << n), dtype=np.int64)
        X = ((ids[:, None] >> bits) & 1).astype(float)
        s1, s2 = inst.slacks(X)
        f = inst.base(X) + inst.slack_penalty * (("c1" not in drop) * s1 + ("c2" not in drop) * s2)
        k = X.sum(axis=1)
        f = np.where((k >= inst.L) & (k <= inst.U), f, np.inf)
        i = int(np.argmin(f))
        if f[i] < best:
            best, best_x = float(f[i]), X[i].astype(np.int64)
    return best, best_x
