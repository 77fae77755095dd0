"""The contact-fem command line: JSON keys, tables, plots, errors."""
import json

import pytest

from contact_fem.cli import main

HERTZ_KEYS = ["nu", "E", "radius", "deflection", "force", "contact_radius", "p_max", "tau_max", "tau_max_depth"]
MINDLIN_KEYS = ["nu", "mu", "ratio", "kt0_over_kn", "stick_radius_over_b", "tangential_stiffness_over_kt0",
                "dissipation"]


@pytest.mark.slow
def test_hertz_json(capsys):
    assert main(["hertz", "--nu", "0.3", "--E", "1e9", "--radius", "0.01", "--deflection", "1e-5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == HERTZ_KEYS
    # F = (E~ sqrt(a)/3) h^(3/2) with a = 0.02, E~ = 1e9/0.91: 1 % (issue tolerance)
    assert out["force"] == pytest.approx(1e9 / 0.91 * 0.02 ** 0.5 / 3 * 1e-5 ** 1.5, rel=0.01)


@pytest.mark.slow
def test_mindlin_table_and_plots(capsys, tmp_path):
    assert main(["mindlin", "--nu", "0.3", "--mu", "0.5", "--ratio", "0.5", "--plots", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert all(key in text for key in MINDLIN_KEYS)
    assert {p.name for p in tmp_path.iterdir()} == {"mindlin_traction.png", "mindlin_loop.png"}


@pytest.mark.slow
def test_mindlin_json(capsys):
    assert main(["mindlin", "--nu", "0.0", "--mu", "0.3", "--ratio", "0.25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == MINDLIN_KEYS
    assert out["kt0_over_kn"] == pytest.approx(1.0, rel=0.02)   # 2(1 - nu)/(2 - nu) at nu = 0


@pytest.mark.slow
def test_path_json(capsys):
    assert main(["path", "--nu", "0.3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["mu"] is None
    assert out["proportional_over_normal_then_tangential"] == pytest.approx(2.0 / 3.0, rel=0.02)
    assert out["paths"]["rectangle"]["work_law_no_rescale"] < 0 < out["paths"]["rectangle"]["work_law"]


@pytest.mark.parametrize("argv", [["hertz", "--nu", "0.5"], ["hertz", "--nu", "-1.2"],
                                  ["hertz", "--nu", "0.3", "--deflection=-1e-6"],
                                  ["mindlin", "--nu", "0.3", "--mu", "0", "--ratio", "0.5"],
                                  ["mindlin", "--nu", "0.3", "--mu", "0.5", "--ratio", "1.0"],
                                  ["mindlin", "--nu", "0.3", "--mu", "0.5", "--ratio", "-0.1"],
                                  ["path", "--nu", "0.3", "--mu", "-1"]])
def test_bad_input(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("contact-fem")
