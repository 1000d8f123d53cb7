"""Statistical linearization at any level, from the generated model's own elements (issue 12).

The thesis's SL (:class:`railgen.solvers.sl.statlin.StatisticalLinearization`) needs the thesis level, whose
wheel/rail terms are odd functions of the excursion with one gain each (4.42)-(4.46).  At the other levels the
wheel/rail terms are products of even and odd functions of the excursion with the motion (``Delta_3(y) psi``, the
creepages' geometric coefficients, a saturated creep force of two creepages), and a scalar describing function
cannot take them.  Here every wheel/rail element ``h(z)`` that the derivation identified (one per wheelset, its
inputs ``z``: the excursion and the motion variables its terms hold, manifest ``elements``) is replaced by

    h(z) ~ E[h] + G (z - E z),   G = E[dh/dz]    (Atalik and Utku; Kazakov for one input),

with the expectations over the joint Gaussian of the element's inputs (means and covariances from the spectral
integral (4.23)-(4.25)), by Gauss-Hermite quadrature of the generated element function
(:func:`railgen.solvers.sl.gaussian_gains.gaussian_expectation`: Stein's form, the motion inputs in which the element is
a polynomial integrated exactly, a stated order in the excursion and an error estimate at the solution).  The
suspension elements keep their describing functions (4.53), (4.55), (4.58).  The equivalent linear system is the
generated ``eqlin_elements`` with these gains.

A geometry that is not mirror-symmetric (a wheel diameter difference) gives the elements a mean output and the
response a mean: that is the root of the static equivalent equation, solved for every covariance of the iteration
(:meth:`ElementStatisticalLinearization.mean_response`), with the suspension's describing functions about their
biased inputs.

The self-consistency condition is now one on the joint statistics of the inputs: the covariance of the inputs of
every element, and the rms of every other input, must reproduce themselves.  In the solvers' coordinates the
unknowns are, per element, the Cholesky factor of its inputs' covariance as ``[log L_kk; L_jk / ref_j]``, so the
Newton solver, the
continuation in speed and the stability analysis of the thesis's SL (:mod:`railgen.solvers.sl.fixed_point`,
:mod:`railgen.solvers.sl.continuation`, :mod:`railgen.solvers.stability.sweep`) take this problem as they take that one.

An element that is a polynomial of degree <= 2 in every input but the excursion (the thesis level, and the general
level with linear creep) has its expectations in closed form from its value, gradient and Hessian on the knots
(:func:`railgen.solvers.sl.gaussian_gains.polynomial_table_expectation`, the same numbers as the rule on its nodes),
and then, on a mirror-symmetric geometry, the condition has an exact Jacobian (:meth:`ElementStatisticalLinearization.
_exact_log_jacobian`: forward-mode derivatives of the closed forms, the transfer functions' sensitivity, the
Cholesky factor's derivative).  Elsewhere (a saturated creep force, an asymmetric geometry) the Jacobian is by
differences, with Broyden updates between fresh ones.
"""
from __future__ import annotations

import numpy as np
from scipy import special

from .describing import biased_coulomb_gain, biased_deadband_gain, biased_hardening_gain
from .gaussian_gains import gaussian_expectation, polynomial_table_expectation
from .equivalent_linear import StatisticalLinearization, default_grid, thesis_grid
from ..simulation.track import track_input as _track_input
from .wheel_rail_gains import OutOfTableError

__all__ = ["ElementStatisticalLinearization", "DEFAULT_ORDER", "TABLE_TAIL"]

#: the Gauss-Hermite order in each input other than the excursion in which an element is not a polynomial (the
#: creepages' variables of a saturated creep force), capped so that a rule has at most about 65536 nodes (the
#: excursion takes the geometry table's knots, the polynomial inputs their exact order)
DEFAULT_ORDER = 48
#: the largest share of an excursion's Gaussian allowed beyond the geometry table (as for the tables route)
TABLE_TAIL = 0.02
_MAX_NODES = 4096            # times 16: the node budget of one element's rule
_COMPILE_ABOVE = 1e5         # instructions times nodes above which an element's mapped function is compiled


class ElementStatisticalLinearization(StatisticalLinearization):
    """Statistical linearization of a generated model at any level, by its wheel/rail elements (Gaussian inputs).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level and creep law (the model must have the element form: ``eqlin_elements``).
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry the element functions read: a table on its own grid (its rows are the knots of the
        quadrature in the excursion), or an array on the model's grid (columns r_L, r_R, delta_L, delta_R, phi);
        the Appendix D gain tables do not apply here.
    speed_mph : float
    track_class : int
        FRA class 1-6.
    grid : {"thesis", "dense"} or array_like
        Frequency grid [Hz].
    scheme : {"newton", "anderson", "thesis"}
        As for :class:`~railgen.solvers.sl.statlin.StatisticalLinearization` (the thesis scheme steps every unknown,
        correlations included, by its own secant).
    sigma_low : float
        Bolster yaw-rate rms below which the Coulomb gain is held (Section 4.4) [rad/s].
    parameters : dict, optional
        Overrides of the model's parameters by name.
    tol, max_iterations
        Of the fixed-point solver.
    order : int, optional
        Gauss-Hermite order in each non-polynomial input of an element (default :data:`DEFAULT_ORDER`, lowered for
        an element with several such inputs so that its rule has at most 4096 nodes).
    thesis_bounds : (float, float)
        Bounds on the thesis scheme's step factor.
    label : str
        What ``geometry`` is (reported as the case's ``gains``).

    Notes
    -----
    The Gaussian assumption is the method's: the excursions are far from Gaussian once the flanges are reached
    (Section 3.4), and there this SL underestimates the rms (docs/levels.md compares it with simulations).
    """

    def __init__(self, model, geometry, speed_mph=40.0, track_class=6, grid="thesis", *, scheme="newton",
                 sigma_low=1e-3, parameters=None, tol=None, max_iterations=60, order=None,
                 thesis_bounds=(0.01, 1.0), label="custom geometry"):
        from .fixed_point import SCHEMES
        if "eqlin_elements" not in model.manifest["functions"]:
            raise ValueError(f"model {model.name} has no element form (eqlin_elements); regenerate it with this "
                             "railgen (railgen generate)")
        if geometry is None:
            raise ValueError("the element route reads the wheel/rail geometry through the generated element "
                             "functions: give a geometry table (geometry=..., --geometry heumann, conical:0.1, ...)")
        if scheme not in SCHEMES:
            raise ValueError(f"unknown iteration scheme {scheme!r}; known schemes: {', '.join(SCHEMES)}")
        from railgen.geometry import WheelRailTable

        from ..simulation.simulate import _checked_geometry
        if isinstance(geometry, WheelRailTable):
            # a table on its own grid: its rows inside its range are the knots, read by its own lookup
            self.table = _checked_geometry(model, geometry)
            lo, hi = self.table.range_in
            g = self.table.grid_in
            grid_x = g[(g >= lo - 1e-12) & (g <= hi + 1e-12)]
            geometry = None
        else:
            _checked_geometry(model, geometry)                     # the model's default shape
            geometry = np.asarray(geometry, dtype=float)
            self.table = None
            grid_x = model.geometry_grid()
        self.model, self.pdf, self.density, self.blend_speeds_mph = model, "gaussian", None, (40.0, 60.0)
        self.geometry = geometry
        self.table_reach = float(min(-grid_x[0], grid_x[-1]))
        self.knots = grid_x
        self.gain_tables = self.profile = label
        self.p = model.parameters(**(parameters or {}))
        self._pmap = dict(zip(model.parameter_names, self.p))
        self.track = _track_input(track_class)
        self.scheme, self.sigma_low, self.tol, self.max_iterations = scheme, sigma_low, tol, max_iterations
        self.thesis_bounds = tuple(thesis_bounds)
        self.f_hz, self.grid = {"thesis": thesis_grid, "dense": default_grid}[grid]() if isinstance(grid, str) \
            else (np.asarray(grid, float), "custom")
        self.omega = 2 * np.pi * self.f_hz
        self.coordinate_names, self.coordinate_roles = model.coordinates, model.coordinate_roles
        self.n = len(model.coordinates)
        self.m = len(model.manifest["inputs"]) // 2
        self.gain_names = list(model.manifest["element_gains"])
        # the inputs: the nonlinearity inputs (reported as by the thesis's SL), then the elements' other inputs
        reported = list(model.nonlinearity_inputs)
        extra = [c for c in model.manifest["element_inputs"] if c not in reported]
        self.z_names = reported + extra
        Zx1, Zu1 = model.z_maps()(self.p)
        Zx2, Zu2 = model.z_maps("element_inputs")(self.p)
        ch = list(model.manifest["element_inputs"])
        pick = [ch.index(c) for c in extra]
        self.Zx = np.vstack([Zx1.full(), Zx2.full()[pick]])
        self.Zu = np.vstack([Zu1.full(), Zu2.full()[pick]])
        self._eqlin = model.eqlin_stacked("eqlin_elements")
        self._form = model.eqlin_gain_form("eqlin_elements")
        self._shared = {}
        self.order = order
        self._plan_elements()
        self.gain_owner = np.zeros(len(self.gain_names), dtype=int)      # not separable: see log_jacobian
        self._set_speed(float(speed_mph))
        self.initial_sigma()                 # fixes the reference scales of the unknowns (and checks the means)

    # --- the unknowns ---------------------------------------------------------------------------------------------
    def _plan_elements(self):
        m = self.model
        zi = {z: k for k, z in enumerate(self.z_names)}
        gi = {g: k for k, g in enumerate(self.gain_names)}
        self.elements = []
        pairs = []
        for el in m.manifest["elements"]:
            idx = np.array([zi[c] for c in el["inputs"]])
            exact = [k for k, dg in enumerate(el["degrees"]) if dg is not None]
            n_gh = len(idx) - len(exact) - 1          # non-polynomial inputs besides the excursion (on its knots)
            budget = _MAX_NODES * 16 // ((el["polynomial_degree"] + 3) // 2) ** len(exact) // len(self.knots)
            order = self.order or (min(DEFAULT_ORDER, max(3, int(budget ** (1.0 / n_gh)))) if n_gh else
                                   DEFAULT_ORDER)
            if n_gh > 1 and self.order is None:
                order = 3          # several non-polynomial motion inputs: exact to degree 5 in each (see notes)
            rows = len(el["rows"])
            g_idx = np.array([gi[g] for g in el["gains"]]).reshape(rows, len(idx))
            c_idx = np.array([gi[c] for c in el["constants"]])
            self.elements.append({"name": el["name"], "z": idx, "exact": exact, "degree": el["polynomial_degree"],
                                  "order": order, "gains": g_idx, "constants": c_idx,
                                  "rows": np.asarray(el["rows"], dtype=int),
                                  "function": m.function(el["function"]),
                                  "coefficients": m.function(el["coefficients"])})
            pairs += [(a, b) for k, a in enumerate(idx) for b in idx[k + 1:]]
        self.pairs = sorted(set((min(a, b), max(a, b)) for a, b in pairs))
        self.n_sigma = len(self.z_names)
        # the unknowns: per element, the Cholesky factor of its inputs' covariance (log of the conditional
        # deviations, then the entries L_jk / ref_j), and the rms of every other input
        in_element = {int(i) for e in self.elements for i in e["z"]}
        self.blocks = [np.asarray(e["z"]) for e in self.elements] + \
            [np.array([k]) for k in range(self.n_sigma) if k not in in_element]
        self._block_ix = [np.ix_(b, b) for b in self.blocks]
        for e in self.elements:
            e["ix"] = np.ix_(e["z"], e["z"])
        names = []
        for b in self.blocks:
            names += [f"conditional_sigma:{self.z_names[k]}" for k in b]
            names += [f"ratio:{self.z_names[b[j]]},{self.z_names[b[k]]}" for j in range(len(b)) for k in range(j)]
        self.unknown_names = names
        suspension = []
        P = self._pmap
        for zname, info in m.manifest["nonlinear_elements"].items():
            kind = info["kind"]
            if kind == "wheel_rail_geometry":
                continue
            pr = {r: P[v] for r, v in info.get("parameters", {}).items()}
            suspension.append((kind, zi[zname], gi[info["gain"]], pr))
        self.suspension = suspension

    def statistics(self, s):
        """The rms vector and the covariance matrix of the inputs (within each element; zero across) from the
        solver's positive unknowns ``s``."""
        C = np.zeros((self.n_sigma, self.n_sigma))
        for ix, (b, L, _) in zip(self._block_ix, self._block_factors(np.log(np.asarray(s, dtype=float)))):
            C[ix] = L @ L.T
        return np.sqrt(np.diag(C)), C

    def _block_factors(self, x):
        """Per block: its inputs, the Cholesky factor L of its covariance from the unknowns x = log s (diagonal
        exp(x), below it x ref_j) and, for each of the block's unknowns, its position in x and its entry (j, k)."""
        out = []
        pos = 0
        ref_all = self._reference_scales()
        for b in self.blocks:
            d = len(b)
            L = np.diag(np.exp(x[pos:pos + d]))
            entries = [(pos + k, k, k) for k in range(d)]
            pos += d
            ref = ref_all[b]
            for j in range(d):
                for k in range(j):
                    L[j, k] = x[pos] * ref[j]
                    entries.append((pos, j, k))
                    pos += 1
            out.append((b, L, entries))
        return out

    def unknowns(self, C) -> np.ndarray:
        """The solver's positive unknowns of a covariance matrix of the inputs: per block (an element's inputs,
        or one other input) the Cholesky factor L as exp([log L_kk; L_jk / ref_j]), ref the fixed reference
        scales (:meth:`_reference_scales`; ``abs(L_jk) <= sigma_j``, so these stay of order one).  The conditional deviations
        stay well scaled where two inputs are almost fully correlated (a wheelset's lateral velocity and the
        alignment's rate at low speed), where a correlation coefficient would sit at 1 - 1e-6."""
        out = []
        for b, ix in zip(self.blocks, self._block_ix):
            S = C[ix]
            try:
                L = np.linalg.cholesky(S)
            except np.linalg.LinAlgError:
                w, V = np.linalg.eigh(S)
                L = np.linalg.cholesky((V * np.clip(w, 1e-300 + 1e-14 * w.max(), None)) @ V.T)
            dg = np.diag(L)
            ref = self._reference_scales()[b]
            out.append(np.log(dg))
            out.append(np.array([L[j, k] / ref[j] for j in range(len(b)) for k in range(j)]))
        return np.exp(np.concatenate(out))

    def _reference_scales(self) -> np.ndarray:
        """Fixed scales of the inputs that make the off-diagonal entries L_jk of the Cholesky factors
        dimensionless (an input's entries are in its own unit): the rms values of the first pass of :meth:`initial_sigma`, made once per
        case and shared with its other speeds, so that the unknowns mean the same along a branch."""
        ref = self._shared.get("reference_scales")
        return np.ones(self.n_sigma) if ref is None else ref

    # --- gains ----------------------------------------------------------------------------------------------------
    def _element_gain(self, e, C, mean=None, estimate=False):
        idx = e["z"]
        S = C[e["ix"]]                                # positive semidefinite by construction (a Cholesky product)
        m = np.zeros(len(idx)) if mean is None else np.asarray(mean, dtype=float)[idx]
        s_dy = float(np.sqrt(S[0, 0]))
        tail = 0.5 * float(special.erfc((self.table_reach - m[0]) / (np.sqrt(2.0) * s_dy)) +
                           special.erfc((self.table_reach + m[0]) / (np.sqrt(2.0) * s_dy))) if s_dy > 0 else \
            float(abs(m[0]) > self.table_reach)
        if tail > TABLE_TAIL:
            raise OutOfTableError(f"{self.z_names[idx[0]]}: rms {s_dy:.3g} in about a mean of {m[0]:.3g} in puts "
                                  f"{tail:.2g} of its Gaussian beyond the geometry table (+-{self.table_reach:g} in)",
                                  s_dy, 0.0, self.table_reach)
        if not estimate and e["degree"] <= 2 and e["exact"] == list(range(1, len(idx))):
            # polynomial in every input but the excursion: the rule's sums in closed form from the element's
            # value, gradient and Hessian on the knots (the same numbers to rounding; None off the knots)
            got = polynomial_table_expectation(lambda y: self._taylor_at(e, y), m, S, self.knots,
                                               exact_degree=e["degree"], order=e["order"])
            if got is not None:
                return got
        values, jacobian = self._element_values(e)
        return gaussian_expectation(values, m, S, e["order"], method="stein",
                                    exact_inputs=e["exact"], exact_degree=e["degree"], estimate=estimate,
                                    table_input=0, table_knots=self.knots, jacobian=jacobian)

    def _element_values(self, e):
        """The element's outputs (and Jacobian in its inputs, the table held fixed) on a batch of input rows: its
        coefficients at the rows' excursions (on the table's knots: from a table of them made once per speed),
        then its generated function mapped over the batch (the mapped Functions made once per batch size)."""
        maps = self._model_cache().setdefault(("element", e["name"]), {})

        def mapped(key, f, r, groups):
            """``f`` over ``groups`` groups of ``r`` nodes that share their coefficients (a knot of the table):
            the coefficients are passed once per group (CasADi's conversion of a large numpy array costs more
            than the evaluation)."""
            g = maps.get((key, r, groups))
            if g is None:
                import casadi as ca
                # MX: the inner map stays a loop over calls of f (SX would inline r copies of it)
                z, c = (ca.MX.sym(f.name_in(k), f.size1_in(k), r if k == 0 else 1) for k in range(2))
                inner = ca.Function(f"{f.name()}_group", [z, c], f.map(r).call([z, c]))
                g = inner.map(groups)
                if f.n_instructions() * r * groups > _COMPILE_ABOVE:
                    # a large element on many nodes: compiled to C, about 5 times faster than CasADi's virtual
                    # machine (cached in the user cache; interpreted without a compiler)
                    from railgen.models import compile_function
                    g = compile_function(g, f"{self.model.name}-{self.model.manifest['key'][:16]}-{e['name']}"
                                            f"-{key}-{r}x{groups}")
                from railgen.models import NumpyFunction
                g = maps[(key, r, groups)] = NumpyFunction(g)    # numpy in and out without conversions
            return g

        def call(key, f, Z):
            n = Z.shape[0]
            k = self._nearest_knots(Z[:, 0])
            if k is not None:
                change = np.flatnonzero(k[1:] != k[:-1])
                r = int(change[0]) + 1 if len(change) else n
                if n % r == 0 and np.all(k.reshape(-1, r) == k[::r, None]):
                    C = self._coefficient_table(e)[k[::r]]
                    return mapped(key, f, r, n // r)(Z.T, C.T)
            # nodes off the knots (a Gaussian narrower than the knot spacing): per node, padded to a power of two
            # so that the mapped (and perhaps compiled) Functions are few
            size = 1 << max(int(n - 1).bit_length(), 4)
            Zp = np.vstack([Z, np.repeat(Z[-1:], size - n, axis=0)])
            return [o[:, :n * o.shape[1] // size] for o in
                    mapped(key, f, 1, size)(Zp.T, self._coefficients_at(e, Zp[:, 0]).T)]

        def with_jacobian():
            """The element's outputs and their Jacobian in its inputs in one Function (one pass over the nodes,
            the subexpressions shared)."""
            f = maps.get(("values_jacobian_function",))
            if f is None:
                import casadi as ca
                el = e["function"]
                z, c = (ca.SX.sym(el.name_in(k), el.sparsity_in(k)) for k in range(2))
                h = el(z, c)
                f = maps[("values_jacobian_function",)] = ca.Function("element_values_jacobian", [z, c],
                                                                      [h, ca.densify(ca.jacobian(h, z))])
            return f

        last = {}

        def values(Z):
            if not needs_jacobian:
                return call("values", e["function"], Z)[0].T
            F, J = call("values_jacobian", with_jacobian(), Z)                 # J: (m, n d), node-major blocks
            last["nodes"], last["jacobian"] = Z, J
            return F.T

        def jacobian(Z):
            if last.get("nodes") is not Z:
                values(Z)
            n = Z.shape[0]
            J = last.pop("jacobian")
            last.pop("nodes")
            return J.reshape(e["function"].numel_out(0), n, Z.shape[1]).transpose(1, 0, 2)
        needs_jacobian = len(e["exact"]) < len(e["z"]) - 1
        return values, (jacobian if needs_jacobian else None)

    def _taylor_at(self, e, dy):
        """(a, B, Q) of an element polynomial in its motion inputs v at excursions ``dy`` on the table's knots: its
        value, gradient and Hessian in v at v = 0, shapes (K, m), (K, m, r), (K, m, r, r) (Q None for degree 1),
        from a table on every knot made once per speed; None where ``dy`` is off the knots."""
        tables = self.__dict__.setdefault("_taylor_tables", {})
        table = tables.get(e["name"])
        if len(dy) == len(self.knots) and np.max(np.abs(dy - self.knots)) <= 1e-9 * max(1.0, self.table_reach):
            k = slice(None)                       # the rule's nodes are the knots (no nodes added between them)
        else:
            k = self._nearest_knots(dy)
            if k is None:
                return None
        if table is None:
            table = tables[e["name"]] = self._taylor_table(e)
        a, B, Q = table
        return a[k], B[k], (None if Q is None else Q[k])

    def _taylor_table(self, e):
        """(a, B, Q) on every knot at this speed.  The element's coefficients are c0 + c1 V + c2 / V in the speed
        (as the equivalent system's, :meth:`_affine_values`), so three speeds fix the table for a case and its
        other speeds (checked at a fourth; where that fails, evaluated at every speed)."""
        el = e["function"]
        d, m_out = el.numel_in(0), el.numel_out(0)
        r = d - 1
        if el.size1_in(0) != d:
            raise ValueError(f"element {e['name']}: its input z is not a column of {d} entries")
        fits = self._shared.setdefault("taylor_speed", {})
        coef = fits.get(e["name"])
        if coef is None and fits.setdefault(("first_speed", e["name"]), self.V) == self.V:
            coef = False                        # a single speed so far: evaluated there (the fit pays from the second)
        elif coef is None:
            vs = np.array([300.0, 900.0, 2000.0])
            at = [self._taylor_values(e, v) for v in vs]
            A = np.column_stack([np.ones(3), vs, 1.0 / vs])
            coef = np.linalg.solve(A, np.stack(at).reshape(3, -1))
            v4 = 1300.0
            check = self._taylor_values(e, v4).ravel()
            if not np.allclose(coef[0] + coef[1] * v4 + coef[2] / v4, check, rtol=1e-9,
                               atol=1e-12 * max(np.abs(check).max(), 1.0)):
                coef = False
            fits[e["name"]] = coef
        if coef is False:
            flat = self._taylor_values(e, self.V)
        else:
            flat = (coef[0] + coef[1] * self.V + coef[2] / self.V).reshape(-1, len(self.knots))
        K = len(self.knots)
        a = flat[:m_out].T                                                      # (K, m)
        B = flat[m_out:m_out * (1 + r)].T.reshape(K, r, m_out).transpose(0, 2, 1)   # vec is column-major: J[i, j]
        Q = flat[m_out * (1 + r):].T.reshape(K, r, r, m_out).transpose(0, 3, 2, 1) if e["degree"] == 2 else None
        return a, B, Q

    def _taylor_values(self, e, V) -> np.ndarray:
        """The element's value, vec of its gradient and of its Hessian in the motion inputs at zero, on every knot
        at speed V, stacked as rows (columns: the knots)."""
        f = self._model_cache().get(("taylor", e["name"]))
        el = e["function"]
        if f is None:
            import casadi as ca
            z, c = (ca.SX.sym(el.name_in(k), el.sparsity_in(k)) for k in range(2))
            zv = ca.vec(z)
            h = ca.vec(el(z, c))
            J = ca.jacobian(h, zv[1:])                                         # (m, r)
            outs = [h, ca.vec(J)] + ([ca.vec(ca.jacobian(ca.vec(J), zv[1:]))] if e["degree"] == 2 else [])
            f = self._model_cache()[("taylor", e["name"])] = ca.Function(f"{el.name()}_taylor", [z, c], outs)
        K = len(self.knots)
        Z = np.zeros((el.numel_in(0), K))
        Z[0] = self.knots
        g = self.geometry_at(self.knots)
        coefficients = np.asarray(self._mapped(e["coefficients"], K)(g.T, self.p, V))
        return np.vstack([np.asarray(o) for o in self._mapped(f, K)(Z, coefficients)])

    def _coefficient_table(self, e) -> np.ndarray:
        """The element's coefficients on every knot of the table (rows), made once per speed."""
        tables = self.__dict__.setdefault("_coefficient_tables", {})
        table = tables.get(e["name"])
        if table is None:
            g = self.geometry_at(self.knots)
            table = tables[e["name"]] = np.asarray(self._mapped(e["coefficients"], len(self.knots))(g.T, self.p,
                                                                                                   self.V)).T
        return table

    def _coefficients_at(self, e, dy) -> np.ndarray:
        """The element's coefficients (its geometric functions of the excursion, parameters and speed) at
        excursions ``dy``: rows of :meth:`_coefficient_table` where they lie on knots, else evaluated there."""
        k = self._nearest_knots(dy)
        if k is not None:
            return self._coefficient_table(e)[k]
        return np.asarray(self._mapped(e["coefficients"], len(dy))(self.geometry_at(dy).T, self.p, self.V)).T

    def _nearest_knots(self, dy):
        """Indices of the knots that ``dy`` lies on (None unless every value is on one)."""
        dy = np.asarray(dy, dtype=float)
        k = np.clip(np.searchsorted(self.knots, dy), 1, len(self.knots) - 1)
        k = np.where(np.abs(self.knots[k - 1] - dy) < np.abs(self.knots[k] - dy), k - 1, k)
        return k if np.all(np.abs(self.knots[k] - dy) <= 1e-9 * max(1.0, self.table_reach)) else None

    def geometry_at(self, dy) -> np.ndarray:
        """The geometry (r_L, r_R, delta_L, delta_R, phi, d phi / d dy) at excursions ``dy``, as the generated
        ``geometry_at`` (the rhs's lookup) gives it: that lookup is piecewise linear, with breaks at the table's
        knots (the columns) and at the cells' midpoints (the slope), so it is read once on the knots and the
        midpoints and interpolated linearly between them, which is exact inside the table (the rule's nodes lie
        there; the test checks it against the generated function)."""
        dy = np.asarray(dy, dtype=float)
        if self.table is not None:
            return self._table_geometry_at(dy)
        fine = self.__dict__.get("_fine_geometry")
        if fine is None:
            # a function of the geometry alone: made once per geometry for every case of the model in this thread
            cache = self._model_cache().setdefault("fine_geometry", {})
            key = (self.geometry.tobytes(), self.geometry.shape, self.knots.tobytes())
            fine = cache.get(key)
            if fine is None:
                x = np.union1d(self.knots, 0.5 * (self.knots[1:] + self.knots[:-1]))
                f = self.model.function("geometry_at")
                if len(cache) > 16:
                    cache.clear()
                fine = cache[key] = (x, np.asarray(self._mapped(f, len(x))(x[None, :], self.geometry)).T)
            self._fine_geometry = fine
        x, values = fine
        k = self._nearest_knots(dy)
        if k is not None:
            return values[2 * k]
        if np.any(dy < x[0]) or np.any(dy > x[-1]):
            f = self.model.function("geometry_at")         # beyond the table: the lookup's own extrapolation
            return np.asarray(self._mapped(f, len(dy))(dy[None, :], self.geometry)).T
        return np.stack([np.interp(dy, x, values[:, c]) for c in range(values.shape[1])], axis=1)

    def _table_geometry_at(self, dy) -> np.ndarray:
        """The geometry at ``dy`` from a table of its own grid, by its own lookup (the rhs's), once per distinct
        excursion (the quadrature's nodes repeat on the knots)."""
        cache = self.__dict__.setdefault("_table_cache", {})
        key = dy.tobytes()
        if key not in cache:
            f = self.table.lookup(self.model.geometry_columns)
            u, inverse = np.unique(dy, return_inverse=True)
            vals = np.asarray(self._mapped(f, len(u))(u[None, :])).T
            if len(cache) > 64:
                cache.clear()
            cache[key] = vals[inverse]
        return cache[key]

    def _model_cache(self) -> dict:
        """CasADi maps (and their buffers) of this model's functions, shared by every SL of the model in this thread
        (the cases of a branch, a sweep, a study): making a map costs more than calling it."""
        import threading
        caches = self.model.__dict__.setdefault("_element_sl_maps", {})
        return caches.setdefault(threading.get_ident(), {})

    def _mapped(self, f, n):
        """``f.map(n)``, made once per function and size (making a map costs more than calling it)."""
        maps = self._model_cache().setdefault("maps", {})
        g = maps.get((f.name(), n))
        if g is None:
            g = maps[(f.name(), n)] = f.map(n)
        return g

    def gains(self, s) -> np.ndarray:
        """The gain vector (manifest ``element_gains``) at the solver's unknowns ``s``: every wheel/rail element's
        G = E[dh/dz] and c = E[h] - G E[z] by quadrature, every suspension element's describing gain (4.53), (4.55),
        (4.58), biased by its input's mean where it has one (:func:`~railgen.solvers.sl.describing.biased_deadband_gain`);
        all at the mean response of these statistics (:meth:`mean_response`)."""
        return self._solved(s)[0].copy()

    def mean_response(self, s) -> np.ndarray:
        """The mean of the coordinates at the solver's unknowns ``s``: the root of the static equivalent equation

            E[residual] = K_lin mu + sum_e T_e E[h_e(z)] + sum_s T_s E[f_s(z_s)] = 0,

        the expectations over the inputs' Gaussian of mean Zq mu and the covariance of ``s`` (the equivalent form
        of (4.17) with a bias: each element is replaced by E[h] + G (z - E z)), by Newton's method, whose Jacobian
        is the equivalent stiffness K_eq (d E[h] / d mu = E[dh/dz] Zq for a Gaussian).  Zero when every element is
        odd (a mirror-symmetric geometry): then the first residual vanishes and no step is taken.  Coordinates that
        no stiffness holds (a slider behind Coulomb friction) take the least-norm mean, zero."""
        return self._solved(s)[1].copy()

    def _solved(self, s):
        key = np.asarray(s, dtype=float).tobytes()
        cache = self.__dict__.setdefault("_gain_cache", {})
        got = cache.get(key)
        if got is not None:
            return got
        sigma, C = self.statistics(s)
        K0, T, Zq = self._mean_maps()
        mu = self.__dict__.get("_mean_guess", np.zeros(self.n)).copy()
        last = np.inf
        for _ in range(40):
            mz = Zq @ mu
            g, r = self._gains_at(sigma, C, mz, T)
            r = r + K0 @ mu
            if not np.any(r):
                break
            K = self.matrices(g)[2]
            step = np.linalg.lstsq(K, -r, rcond=1e-12)[0]
            size = np.max(np.abs(Zq @ step) / (sigma + 1e-14 * np.abs(mz) + 1e-300))
            if size <= 1e-12:
                # a step at the rounding floor of the residual (a mirror-symmetric geometry, whose mean force is
                # a sum of cancelling terms): the mean stays where it is, with the gains evaluated there, so
                # that the elements a difference step does not move keep their cached expectations
                break
            mu = mu + step
            # converged: the step a billionth of the fluctuation (Newton's is quadratic), or at the rounding floor
            # (a step that no longer halves, below a millionth of it)
            if size <= 1e-9 or (size <= 1e-6 and size > 0.5 * last):
                g, _ = self._gains_at(sigma, C, Zq @ mu, T)
                break
            last = size
        else:
            raise RuntimeError("the mean response did not converge in 40 Newton steps of the static equivalent "
                               f"equation (last step {np.max(np.abs(Zq @ step)):.3g} in the inputs' units); the "
                               "geometry's asymmetry is too large for one equivalent linearization about the mean")
        self._mean_guess = mu
        if len(cache) > 512:
            cache.clear()
        cache[key] = (g, mu)
        return g, mu

    def _mean_maps(self):
        """(K_lin, T, Zq): the stiffness of the linear part (zero gains), per suspension element on a displacement
        the column T_s through which its force enters the equations (K(e_s) - K(0) = T_s Zq_s, rank one by
        virtual work), and the inputs' map on the coordinates.  A wheel/rail element's outputs are its residual
        rows themselves."""
        got = self.__dict__.get("_mean_map_cache")
        if got is not None:
            return got
        zero = np.zeros(len(self.gain_names))
        K0 = self.matrices(zero)[2]
        Zq, _ = self._z_split()
        T = {}
        for kind, iz, ig, pr in self.suspension:
            zq = Zq[iz]
            if not np.any(zq):
                continue                      # an input on rates only: its mean is zero
            unit = zero.copy()
            unit[ig] = 1.0
            dK = self.matrices(unit)[2] - K0
            t = dK @ zq / (zq @ zq)
            if np.max(np.abs(np.outer(t, zq) - dK)) > 1e-9 * max(np.max(np.abs(dK)), 1e-300):
                raise ValueError(f"the suspension gain {self.gain_names[ig]} does not enter the stiffness as a "
                                 "force on its own input (rank one): regenerate the model (railgen generate)")
            T[ig] = t
        self._mean_map_cache = (K0, T, Zq)
        return self._mean_map_cache

    def _gains_at(self, sigma, C, mz, T):
        """The gains at the inputs' means ``mz`` and covariance ``C``, and the elements' mean forces in the
        equations (sum_e T_e E[h_e] + sum_s T_s E[f_s])."""
        g = np.zeros(len(self.gain_names))
        force = np.zeros(self.n)
        per_element = self.__dict__.setdefault("_element_cache", {})
        if len(per_element) > 4096:
            per_element.clear()
        for k, e in enumerate(self.elements):
            idx = e["z"]
            ek = (k, C[e["ix"]].tobytes(), mz[idx].tobytes())   # a difference step moves one element
            r = per_element.get(ek)
            if r is None:
                r = per_element[ek] = self._element_gain(e, C, mz)
            g[e["gains"]] = r.gain
            g[e["constants"]] = r.mean_value - r.gain @ mz[idx]
            force[e["rows"]] += r.mean_value
        for kind, iz, ig, pr in self.suspension:
            b = self._suspension_gain(kind, pr, mz[iz], sigma[iz])
            g[ig] = b.gain
            if ig in T:
                force += T[ig] * b.mean_force
        return g, force

    def _suspension_gain(self, kind, pr, mean, sigma):
        """A suspension element's describing function about a biased input (4.53), (4.55), (4.58)."""
        if kind == "deadband_spring":
            return biased_deadband_gain(pr["stiffness"], pr["clearance"], mean, sigma)
        if kind == "hardening_spring":
            return biased_hardening_gain(pr["stiffness"], pr["stiffness_outside"], pr["linear_range"], mean, sigma)
        if kind == "coulomb":
            return biased_coulomb_gain(pr["breakout"], mean, sigma, self.sigma_low)
        raise ValueError(f"no describing function for a {kind} element")

    def quadrature_report(self, s) -> dict:
        """Per wheel/rail element at the unknowns ``s``: order, error estimate (against order 2n + 1), nodes."""
        _, C = self.statistics(s)
        mz = self._mean_maps()[2] @ self.mean_response(s)
        out = {}
        for e in self.elements:
            r = self._element_gain(e, C, mz, estimate=True)
            out[e["name"]] = {"order": int(r.orders[0]), "error_estimate": float(r.error_estimate),
                              "estimated_against_order": int(r.orders[-1]), "n_evaluations": int(r.n_evaluations),
                              "method": r.method, "largest_gain": float(np.max(np.abs(r.gain)))}
        return out

    # --- the condition ----------------------------------------------------------------------------------------------
    def covariance_of(self, gains) -> np.ndarray:
        """The covariance matrix of the inputs of the equivalent system at these gains (4.23)-(4.25)."""
        Y, Hz, mats = self.response(gains)
        self._last_response = (gains, Y, Hz, mats)
        y = Hz * np.sqrt(self.S)[:, None]
        integrand = np.real(y[:, :, None] * np.conj(y[:, None, :]))
        return np.trapezoid(integrand, self.omega, axis=0)

    def computed_sigma(self, s):
        """The unknowns that the equivalent system at the gains of ``s`` reproduces (positive coordinates)."""
        return self.unknowns(self.covariance_of(self.gains(s)))

    def sigma_of(self, gains):
        return np.sqrt(np.diag(self.covariance_of(gains)))

    def log_jacobian(self, x, side: int = 0):
        """F(x) = log S(exp x) - x and its Jacobian: by forward differences (the gains are quadratures of tables),
        updated between fresh ones by Broyden's rank-one formula while the residual falls by half a step (a fresh
        one every fourth call, on a stall, when the solver finds no descent along an updated one
        (:meth:`refresh_jacobian`), and for the one-sided Jacobians ``side`` of the solver's fallback)."""
        x = np.asarray(x, dtype=float)
        exact = self._exact_log_jacobian(x) if side == 0 else None
        if exact is not None:
            self.__dict__.pop("_broyden", None)
            return exact
        F0 = np.log(self.computed_sigma(np.exp(x))) - x
        last = self.__dict__.get("_broyden")
        if side == 0 and last is not None:
            x1, F1, J1, age = last
            dx = x - x1
            if age < 3 and np.max(np.abs(F0)) < 0.5 * np.max(np.abs(F1)) and dx @ dx > 0:
                J = J1 + np.outer(F0 - F1 - J1 @ dx, dx) / (dx @ dx)
                self._broyden = (x, F0, J, age + 1)
                return F0, J
        J = self._difference_jacobian(x, F0, side)
        self._broyden = (x, F0, J, 0)
        return F0, J

    def _closed_form(self, e) -> bool:
        """Whether an element's expectations are taken in closed form (a polynomial in every input but the
        excursion, of degree <= 2: :func:`~railgen.solvers.sl.gaussian_gains.polynomial_table_expectation`)."""
        return e["degree"] <= 2 and e["exact"] == list(range(1, len(e["z"])))

    def _exact_log_jacobian(self, x):
        """``(F, dF/dx)`` exactly, where every element is taken in closed form and the mean response vanishes (a
        mirror-symmetric geometry); None otherwise (then by differences).

        The chain x -> C (the blocks' Cholesky factors) -> gains -> C' (the equivalent system's covariance)
        -> x' (the unknowns of C'): dC = dL L^T + L dL^T per unknown; the elements' gains by forward-mode
        differentiation of their closed forms, the suspension's describing functions by central differences in
        their rms; dC' by the sensitivity of the transfer functions, dY = A^-1 (db - dA Y) at every frequency
        (one stacked solve for every unknown); dx' by the derivative of the Cholesky factor,
        dL' = L' Phi(L'^-1 dC' L'^-T) (Phi: the lower triangle, its diagonal halved)."""
        if not all(self._closed_form(e) for e in self.elements) or self._affine is None:
            return None
        s = np.exp(x)
        g, mu = self._solved(s)
        if np.any(mu):
            return None
        sigma, C = self.statistics(s)
        factors = self._block_factors(x)
        nu, nz = len(x), self.n_sigma
        dC = np.zeros((nu, nz, nz))
        for b, L, entries in factors:
            ref = self._reference_scales()[b]
            for u, j, k in entries:
                dL = np.zeros_like(L)
                dL[j, k] = L[j, k] if j == k else ref[j]
                dC[u][np.ix_(b, b)] = dL @ L.T + L @ dL.T
        dg = np.zeros((len(g), nu))
        for k, e in enumerate(self.elements):
            idx = e["z"]
            if not np.array_equal(self.blocks[k], idx):
                return None
            cols = [u for u, _, _ in factors[k][2]]
            got = polynomial_table_expectation(lambda y: self._taylor_at(e, y), np.zeros(len(idx)),
                                               C[e["ix"]], self.knots, exact_degree=e["degree"],
                                               directions=(dC[cols][:, idx][:, :, idx], None))
            if got is None:
                return None
            _, dEf, dK = got
            dg[np.ravel(e["gains"])[:, None], cols] = dK.reshape(len(cols), -1).T
            dg[np.asarray(e["constants"])[:, None], cols] = dEf.T
        dsigma = np.einsum("uii->iu", dC) / (2.0 * sigma[:, None])
        for kind, iz, ig, pr in self.suspension:
            h = 1e-6 * sigma[iz]
            slope = (self._suspension_gain(kind, pr, 0.0, sigma[iz] + h).gain -
                     self._suspension_gain(kind, pr, 0.0, sigma[iz] - h).gain) / (2.0 * h)
            dg[ig] += slope * dsigma[iz]
        # the equivalent system's covariance and its derivative along every unknown
        R, Y, Hz, _ = self._system(g)
        dmats = self.matrix_derivatives(g)
        used = np.flatnonzero(np.any(dg != 0.0, axis=1))
        dM, dCm, dKm, dB0, dB1 = (np.tensordot(dg[used].T, dm[used], axes=1) for dm in dmats)
        w2, w3, e_in, jw, _ = self._grid_constants()
        nw, n = Y.shape

        def times_y(D, V):                      # D (nu, n, k) applied to every row of V (nw, k): (nw, nu, n)
            Dt = D.reshape(-1, D.shape[2]).T    # real: two real products (numpy's complex-by-real one is slow)
            return (V.real @ Dt + 1j * (V.imag @ Dt)).reshape(nw, nu, n)
        rhs = times_y(dB0, e_in) + jw[:, :, None] * times_y(dB1, e_in) - times_y(dKm, Y) \
            - 1j * w3[:, :, :1] * times_y(dCm, Y)
        if not self.mass_is_constant:
            rhs += w2[:, :, :1] * times_y(dM, Y)
        dY = R.solve(rhs.transpose(0, 2, 1)).transpose(0, 2, 1)                          # (nw, nu, n)
        Zq, Zv = self._z_split()
        dHz = dY @ Zq.T + jw[:, :, None] * (dY @ Zv.T)                                    # (nw, nu, nz)
        q = self._trapezoid_weights() * self.S                                            # (nw,)
        # dC'_ab = sum_w q_w Re(dHz_a conj(Hz_b) + Hz_a conj(dHz_b)): one product over the frequencies
        X = np.real((dHz * q[:, None, None]).reshape(nw, -1).T @ np.conj(Hz)).reshape(nu, nz, nz)
        dCn = X + X.transpose(0, 2, 1)
        Cn = np.real((Hz * q[:, None]).T @ np.conj(Hz))
        F = np.empty(nu)
        J = np.empty((nu, nu))
        for b, _, entries in factors:
            try:
                Lc = np.linalg.cholesky(Cn[np.ix_(b, b)])
            except np.linalg.LinAlgError:
                return None
            Li = np.linalg.inv(Lc)
            P = Li @ dCn[:, b][:, :, b] @ Li.T
            Phi = np.tril(P)
            Phi[:, np.arange(len(b)), np.arange(len(b))] *= 0.5
            dL = Lc @ Phi
            ref = self._reference_scales()[b]
            for u, j, k in entries:
                if j == k:
                    F[u] = np.log(Lc[j, j]) - x[u]
                    J[u] = dL[:, j, j] / Lc[j, j]
                else:
                    F[u] = Lc[j, k] / ref[j] - x[u]
                    J[u] = dL[:, j, k] / ref[j]
        self._last_response = (g, Y, Hz, self.matrices(g))
        return F, J - np.eye(nu)

    def refresh_jacobian(self, x):
        """``(F, J)`` at ``x`` with a fresh difference Jacobian when the last one given there was a Broyden update,
        else None (the solver asks when no step descends along the Jacobian it has)."""
        last = self.__dict__.get("_broyden")
        if last is None or last[3] == 0 or not np.array_equal(last[0], np.asarray(x, dtype=float)):
            return None
        J = self._difference_jacobian(last[0], last[1], 0)
        self._broyden = (last[0], last[1], J, 0)
        return last[1], J

    def _difference_jacobian(self, x, F0, side):
        J = np.empty((len(x), len(x)))
        for k in range(len(x)):
            h = 1e-6 * (1.0 if side >= 0 else -1.0)
            xp = x.copy()
            xp[k] += h
            J[:, k] = (np.log(self.computed_sigma(np.exp(xp))) - xp - F0) / h
        return J

    def initial_sigma(self) -> np.ndarray:
        """A start: 0.1 in of excursion and the suspension elements' own scales (as the thesis's SL; 0.1 in for a
        dead band without clearance), the other
        inputs and the correlations from one pass of the equivalent system at those."""
        got = self._shared.get(("initial", self.V))
        if got is not None:
            return got.copy()
        s0 = np.ones(self.n_sigma)
        P = self._pmap
        for zname, info in self.model.manifest["nonlinear_elements"].items():
            pr = {r: P[v] for r, v in info.get("parameters", {}).items()}
            s0[self.z_names.index(zname)] = {"wheel_rail_geometry": lambda: 0.1,
                                             "deadband_spring": lambda: pr["clearance"] or 0.1,
                                             "hardening_spring": lambda: 0.5 * pr["linear_range"],
                                             "coulomb": lambda: 10.0 * self.sigma_low}[info["kind"]]()
        reported = set(self.model.nonlinearity_inputs)
        C = self.covariance_of(self.gains(self.unknowns(np.diag(s0 ** 2))))     # no ratios: no scales needed
        self._shared.setdefault("reference_scales", np.sqrt(np.diag(C)))
        # the nonlinearity inputs back at their own scales, the correlations kept
        scale = np.ones(self.n_sigma)
        for k, z in enumerate(self.z_names):
            if z in reported:
                scale[k] = s0[k] / np.sqrt(C[k, k])
        s_new = self.unknowns(C * scale[:, None] * scale[None, :])
        self._shared[("initial", self.V)] = s_new
        return s_new.copy()

    def _set_speed(self, speed_mph):
        super()._set_speed(speed_mph)
        self.__dict__.pop("_gain_cache", None)
        self.__dict__.pop("_element_cache", None)
        self.__dict__.pop("_broyden", None)
        self.__dict__.pop("_coefficient_tables", None)
        self.__dict__.pop("_taylor_tables", None)
        self.__dict__.pop("_mean_map_cache", None)

    def case(self) -> dict:
        return {"model": self.model.name, "route": "elements", "gains": self.gain_tables,
                "profile": self.gain_tables, "pdf": "gaussian", "speed_mph": self.speed_mph,
                "track_class": self.track.number, "track": self.track.label, "grid": self.grid,
                "band_hz": [float(self.f_hz[0]), float(self.f_hz[-1])], "scheme": self.scheme,
                "sigma_low": self.sigma_low, "level": self.model.manifest["level"],
                "creep_law": self.model.manifest["creep_law"]}

    def result(self, fp, status=None, message=None, branch=None):
        """As :meth:`StatisticalLinearization.result`, the residual in the unknowns of this condition, and the
        quadrature's order and error estimate per element (``gain_quadrature``)."""
        import dataclasses
        res = super().result(fp, status, message, branch)
        if not res.converged:
            return res
        _, C = self.statistics(fp.sigma)
        corr = {f"{self.z_names[a]},{self.z_names[b]}": float(C[a, b] / np.sqrt(C[a, a] * C[b, b]))
                for a, b in self.pairs}
        mu = self.mean_response(fp.sigma)
        mz = self._mean_maps()[2] @ mu
        return dataclasses.replace(res, gain_quadrature=self.quadrature_report(fp.sigma), correlations=corr,
                                   means=dict(zip(self.z_names, map(float, mz))),
                                   mean_states=dict(zip(self.coordinate_names, map(float, mu))))

    def _solution_residual(self, sigma, var_z) -> float:
        return float(np.max(np.abs(np.log(self.computed_sigma(sigma)) - np.log(sigma))))
