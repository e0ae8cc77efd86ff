"""hcp's relaxed long-wave strain at small overlap h, against an independent reference that stays valid there.

The reference of test_basis_criteria (finite differences of the relaxed energy in the strain, step 4e-5) is
not usable at h << 1e-2: its strain step is larger than the opening bond's overlap. Here the reference is the
lowest eigenvalue of its own D(k) from the pair blocks (tests/reference/basis_lattice_sum.py, nothing from the
package) at its own relaxed shifts (continuation from 0), at small k along the package's u_c: omega^2 / k^2
there is the relaxed Lambda_2 (the inner relaxation is in D(k) itself) up to O(k^2), and it must change sign
between 0.999 gamma_c and 1.001 gamma_c. Seen this way hcp has two regimes at small h: along a close-packed
row (basal and c-axis shear) gamma_c = 2.2541... h, linear as in fcc; under prismatic shear the relaxed
long wave goes later and much more slowly with h (0.0229 at 1e-3, 0.00204 at 1e-6: h^0.35 between them) and
Born fails first.
"""

import numpy as np
import pytest

from reference import basis_lattice_sum as ref
from yieldphonon.model import BasisModel
from yieldphonon.numeric.basis.criteria import basis_stability

ORIENTATIONS = {"x=[2-1-10],y=[0001]": ((2, -1, -1, 0), (0, 0, 0, 1)),
                "x=[2-1-10],y=[01-10]": ((2, -1, -1, 0), (0, 1, -1, 0))}
K = 1e-3


def _reference_lambda(ori, h, gamma, u):
    """omega^2 / k^2 of the reference's lowest branch at k = K along u, at its relaxed state of strain gamma."""
    Q = ref.hex_frame(*ORIENTATIONS[ori])

    def make(g):
        return ref.Crystal(ref.HCP_CELL, ref.HCP_SITES, [0.5, 0.5], [1.0, 1.0], 1 - h, Q, g)

    s = ref.relaxed_shifts(make, gamma, step=min(0.02, abs(gamma) / 20))
    return float(np.linalg.eigvalsh(make(gamma).dynamical_matrix(K * u, s))[0]) / K**2


@pytest.mark.parametrize(("ori", "h"), [("x=[2-1-10],y=[0001]", 1e-4), ("x=[2-1-10],y=[0001]", 1e-6),
                                        ("x=[2-1-10],y=[01-10]", 1e-6)])
def test_relaxed_long_wave_strain_at_small_h_is_the_references_sign_change(ori, h):
    r = basis_stability(BasisModel("hcp", "hertz", h=h, orientation=ori))
    g, u = r.long_wave.gamma, np.array(r.long_wave.soft_direction)
    assert r.stable_at_rest and g is not None and g > 0
    lo, hi = (_reference_lambda(ori, h, g * f, u) for f in (1 - 1e-3, 1 + 1e-3))
    assert lo > 0 > hi, (lo, hi)
    if ori == "x=[2-1-10],y=[0001]":  # along a row: linear in h, as in fcc
        assert r.first == "long-wave" and g / h == pytest.approx(2.2541, abs=2e-4)
    else:  # prismatic: far above the linear law, and Born goes first
        assert r.first == "born" and g > 100 * h


@pytest.mark.parametrize("h", [1e-8, 1e-6, 1e-5])
def test_a_path_cut_short_by_a_singular_shift_hessian_is_refused_not_read_as_stable(h):
    """triangular-ab at these h: the small particle's contacts vanish in float64 (H_ss exactly singular) near
    where the long waves would fail (1.63 h^(1/2) at h = 1e-12 and 1e-9). Nothing fails before the path ends,
    which is not "stable up to gamma_max": a ConvergenceError naming the end (a map records it as an error),
    never a raw LinAlgError (h = 1e-5 failed inside the Born root) or gamma_c = None."""
    from yieldphonon.errors import ConvergenceError

    with pytest.raises(ConvergenceError, match="singular in float64"):
        basis_stability(BasisModel("triangular-ab", "hertz", h=h))
    r = basis_stability(BasisModel("triangular-ab", "hertz", h=1e-9))  # here the long waves fail first, before it
    assert r.first == "long-wave" and r.gamma_c == pytest.approx(1.632 * 1e-9**0.5, rel=1e-3)
