"""The resolvent of the equivalent system on many frequencies (issue 23): the modal form equals the direct solve at
every frequency, and is refused where it would not be accurate."""
import numpy as np
import pytest

from railgen.models import load_model
from railgen.solvers.sl import equivalent_linear as el
from railgen.solvers.sl.statlin import linearization
from railgen.studies.specs import geometry_from_spec


@pytest.mark.parametrize("name", ["sdp40_half_thesis", "sdp40_full_thesis"])
def test_modal_resolvent_equals_the_direct_solve_on_the_dense_grid(name, monkeypatch):
    """On the dense grid (801 frequencies) the transfer functions Y and Hz of the modal resolvent equal those of the
    stacked LU solve to 1e-10 of their largest entry, and so do A^-1 R and A^-T R for a random R; the thesis grid
    (50 frequencies) keeps the direct solve."""
    model = load_model(name)
    sl = linearization(model, geometry=geometry_from_spec(model, "heumann")[0], speed_mph=55.0, grid="dense")
    gains = sl.gains(sl.initial_sigma())
    modal, Y, Hz, _ = sl._system(gains)
    assert modal.A is None                                           # the modal form was taken
    monkeypatch.setattr(el, "_MODAL_FROM", 10 ** 9)
    direct, Y0, Hz0, _ = sl._system(gains)
    assert direct.A is not None
    assert np.max(np.abs(Y - Y0)) < 1e-10 * np.max(np.abs(Y0))
    assert np.max(np.abs(Hz - Hz0)) < 1e-10 * np.max(np.abs(Hz0))
    R = np.random.default_rng(3).normal(size=(len(sl.omega), sl.n, 4)) + 0j
    for a, b in ((modal.solve(R), direct.solve(R)), (modal.solve_transposed(R), direct.solve_transposed(R))):
        assert np.max(np.abs(a - b)) < 1e-10 * np.max(np.abs(b))
    monkeypatch.undo()
    thesis = linearization(model, geometry=geometry_from_spec(model, "heumann")[0], speed_mph=55.0)
    assert thesis._system(thesis.gains(thesis.initial_sigma()))[0].A is not None


def test_modal_resolvent_is_refused_for_a_singular_mass_or_a_defective_system():
    """A massless coordinate (singular M) and a critically damped oscillator (a double eigenvalue with one
    eigenvector, whose eigenvector matrix is singular) get the direct solve; a well-separated one the modal form,
    equal to 1 / (K - w^2 M + jw C) in closed form."""
    s = 1j * np.linspace(0.1, 10.0, 300)
    M = np.diag([1.0, 0.0])
    C = np.array([[0.2, 0.0], [0.0, 1.0]])
    K = np.array([[1.0, -0.5], [-0.5, 1.0]])
    assert el._Resolvent.modal(M, C, K, s) is None
    one = np.eye(1)
    assert el._Resolvent.modal(one, 2.0 * one, one, s) is None        # (s + 1)^2: a Jordan block
    r = el._Resolvent.modal(one, 0.3 * one, 4.0 * one, s)
    exact = 1.0 / (4.0 + s ** 2 + 0.3 * s)
    got = r.solve(np.ones((len(s), 1, 1)))[:, 0, 0]
    assert np.max(np.abs(got - exact)) < 1e-12 * np.max(np.abs(exact))
