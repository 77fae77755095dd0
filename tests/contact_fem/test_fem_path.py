"""Path dependence (Elata & Berryman 1996) and the cross-check of qsgran's Hertz-Mindlin law."""
import numpy as np
import pytest

from contact_fem.crosscheck import compare, law_path, standard_paths
from contact_fem.model import body_model
from contact_fem.path import fe_path, no_slip_force, normal_then_tangential, proportional, segments

H1, D1 = 2.0, 0.4


@pytest.fixture(scope="module")
def model():
    return body_model(0.3, 10)


@pytest.fixture(scope="module")
def no_slip(model):
    return compare(model, np.inf)


@pytest.fixture(scope="module")
def friction(model):
    return compare(model, 0.3)


@pytest.mark.slow
def test_path_dependence_without_slip(model):
    nt = fe_path(model, *normal_then_tangential(H1, D1, 10), np.inf).ft[-1]
    prop = fe_path(model, *proportional(H1, D1, 200), np.inf).ft[-1]
    # closed forms K_T delta and (2/3) K_T delta; 2 %: the FE no-slip K_T is +1.3 %
    # stiff at n_b = 10 and the proportional force is a Riemann sum (+0.4 % at 200 steps)
    assert nt == pytest.approx(no_slip_force(0.3, H1, D1, "normal_then_tangential"), rel=0.02)
    assert prop == pytest.approx(no_slip_force(0.3, H1, D1, "proportional"), rel=0.02)
    assert prop / nt == pytest.approx(2.0 / 3.0, rel=0.01)       # the FE errors cancel in the ratio


@pytest.mark.slow
def test_law_reproduces_no_slip_path_dependence(no_slip):
    # with mu = inf the incremental law F_T += K_T(h) du_T is the continuum rule
    for name in ("normal_then_tangential", "proportional"):
        assert no_slip[name]["ft_law"] == pytest.approx(no_slip[name]["ft_fe"], rel=0.02)


@pytest.mark.slow
def test_receding_contact_matches_rescale(no_slip):
    # decreasing h at fixed delta: the stuck disk shrinks, F_T = K_T(h) delta (rescale rule)
    row = no_slip["rectangle"]
    assert row["max_difference"] < 0.05          # FE K_T at h1/2 (edge between nodes) is ~3.5 % stiff
    assert row["work_fe"] == pytest.approx(row["work_law"], rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["tangential_cycle", "rectangle", "rectangle_reverse"])
def test_closed_paths_never_create_energy(no_slip, friction, name):
    for res in (no_slip, friction):
        scale = abs(res[name]["ft_fe"]) * D1 + 1e-3
        assert res[name]["work_fe"] >= -1e-9 * scale
        assert res[name]["work_law"] >= -1e-9 * scale


@pytest.mark.slow
def test_without_rescale_the_law_creates_energy(no_slip):
    assert no_slip["rectangle"]["work_law_no_rescale"] < -0.5 * no_slip["rectangle"]["work_law"]


@pytest.mark.slow
def test_continuum_dissipates_more_than_the_law_at_small_amplitude(friction):
    # partial slip dissipates below the Coulomb limit, the law's elastic branch does not
    row = friction["tangential_cycle"]
    assert row["work_fe"] > 0 and row["max_difference"] > 0.05


@pytest.mark.slow
def test_random_closed_paths_law(seed=0):
    """Axis-parallel random cycles from a virgin contact: the rescaled law never creates energy."""
    rng = np.random.default_rng(seed)
    worst_raw = 0.0
    for _ in range(12):
        corners = [(H1, 0.0)]
        for _ in range(4):
            h, d = corners[-1]
            corners.append((rng.uniform(0.3, 1.0) * H1, d))
            corners.append((corners[-1][0], rng.uniform(-1.0, 1.0)))
        corners += [(corners[-1][0], 0.0), (H1, 0.0)]
        h, d = segments([(0.0, 0.0)] + corners, 50)
        for mu, rescale in ((0.3, True), (np.inf, True), (np.inf, False)):
            _, ft, _ = law_path(0.3, mu, h, d, rescale)
            work = float(np.sum(0.5 * (ft[1:] + ft[:-1]) * np.diff(d)))
            # trapezoid error at the onset of sliding: at most K_T step^2/8 < 2e-4 per onset
            if rescale:
                assert work >= -1e-3
            else:
                worst_raw = min(worst_raw, work)
    assert worst_raw < -1e-2


def test_paths_have_closed_cycles():
    for name, (h, d, start) in standard_paths().items():
        if start is not None:
            assert h[start] == pytest.approx(h[-1]) and d[start] == pytest.approx(d[-1])
