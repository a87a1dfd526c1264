"""run_study and Study against the CLI's results.json, the paper and SciPy."""

import json
import pathlib
import subprocess

import numpy as np
import pytest
import scipy.linalg

import quell
from conftest import EXAMPLES, PAPER

CONFIGS = sorted(EXAMPLES.glob("*.json"))


def cli_results(quell_cli, config, out):
    subprocess.run(
        [quell_cli, "study", "--config", str(config), "--out", str(out), "--quiet"], check=True
    )
    return json.loads((out / "results.json").read_text())


def test_every_example_is_covered():
    assert len(CONFIGS) >= 6, CONFIGS


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_run_study_equals_the_cli(quell_cli, config, tmp_path):
    # results.json has no timing fields: the whole file must agree, but for
    # `model.written_outputs`, which says which outputs the written CSVs
    # carry (a model of more than 64 outputs): without `out` none are written.
    expected = cli_results(quell_cli, config, tmp_path / "cli")
    unwritten = json.loads(json.dumps(expected))
    unwritten["model"].pop("written_outputs", None)
    got = quell.run_study(config)
    assert got == unwritten
    # The dict is built from the results' serialization, not parsed from
    # text: the same keys in the same order, and the same types (an int
    # stays an int, a float a float, null None, lists lists).
    assert json.dumps(got) == json.dumps(unwritten)
    assert quell.run_study(str(config), out=tmp_path / "py") == expected
    written = json.loads((tmp_path / "py" / "results.json").read_text())
    assert written == expected
    files = lambda d: sorted(p.relative_to(d).as_posix() for p in d.rglob("*"))
    assert files(tmp_path / "py") == files(tmp_path / "cli")


def test_a_dict_config_is_the_same_study():
    assert quell.run_study(json.loads(PAPER.read_text())) == quell.run_study(PAPER)


def test_the_paper_table_1():
    results = quell.run_study(PAPER)
    costs = {tuple(e["locations"]): e["cost"] for e in results["evaluated"]}
    # Table 1 of Singhal, Sharma & Mangal: J = 2.24, 4.90, 1.71.
    assert [round(costs[(i,)], 2) for i in (1, 2, 3)] == [2.24, 4.90, 1.71]
    assert results["best"]["locations"] == [3]


def continuous(model, location):
    """A_c, B_c of the chain from its M, C, K, F, by numpy."""
    m, c, k, f = model.mass, model.damping, model.stiffness, model.modal_input
    n = m.shape[0]
    minv = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    b = np.vstack([np.zeros((n, 1)), minv @ f[:, [location - 1]]])
    return a, b


def test_design_against_scipy_and_the_paper():
    study = quell.Study(PAPER)
    d = study.design([3])
    # The paper's gain at location 3 (eq. 13) and J (Table 1).
    assert np.allclose(d.k, [[12.3341, -3.4247, -1.1017, -11.5433]], atol=5e-5)
    assert abs(d.cost - 1.7075) < 5e-5
    a_c, b_c = continuous(study.model, 3)
    aug = np.zeros((5, 5))
    aug[:4, :4], aug[:4, 4:] = a_c, b_c
    e = scipy.linalg.expm(aug * 1e-3)
    assert np.allclose(d.a, e[:4, :4], rtol=0, atol=1e-13)
    assert np.allclose(d.b, e[:4, 4:], rtol=0, atol=1e-15)
    x = scipy.linalg.solve_discrete_are(d.a, d.b, np.eye(4), 0.01 * np.eye(1))
    k = np.linalg.solve(0.01 + d.b.T @ x @ d.b, d.b.T @ x @ d.a)
    assert np.linalg.norm(d.p - x) / np.linalg.norm(x) < 1e-9
    assert np.linalg.norm(d.k - k) / np.linalg.norm(k) < 1e-9
    assert np.allclose(d.closed_loop, d.a - d.b @ d.k, rtol=0, atol=1e-14)
    assert abs(d.spectral_radius - max(abs(np.linalg.eigvals(d.closed_loop)))) < 1e-12
    # J = Σₖ (|x₁| + |x₂|) over 10 000 samples, by numpy.
    state, j = np.array([1e-3, 0, 0, 0]), 0.0
    for _ in range(10_000):
        j += abs(state[0]) + abs(state[1])
        state = d.closed_loop @ state
    assert abs(d.cost - j) / j < 1e-10
    assert d.locations == [3] and d.dt == 1e-3 and d.c.shape == (2, 4)


def test_model_arrays():
    model = quell.Study(PAPER).model
    w2 = scipy.linalg.eigh(model.stiffness, model.mass, eigvals_only=True)
    assert np.allclose(model.natural_frequencies_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-12)
    assert model.kind == "chain" and model.dofs == 2 and not model.modal
    assert model.modes.shape == (2, 2) and model.modal_input.shape == (2, 3)
    # Mass-normalised: Φᵀ M Φ = I.
    assert np.allclose(model.modes.T @ model.mass @ model.modes, np.eye(2), atol=1e-12)


def test_beam_model_is_modal():
    model = quell.Study(EXAMPLES / "cantilever-one-patch.json").model
    assert model.kind == "beam" and model.modal
    assert model.natural_frequencies_hz.shape == (6,)
    assert model.modal_input.shape == (6, 20)


def test_config_error_has_the_json_path():
    config = json.loads(PAPER.read_text())
    config["plant"]["chain"]["masses"][1] = -5
    with pytest.raises(quell.ConfigError) as e:
        quell.Study(config)
    assert e.value.path == "plant.chain.masses[1]"
    assert str(e.value).startswith("plant.chain.masses[1]: ")
    assert isinstance(e.value, quell.QuellError)
    config = json.loads(PAPER.read_text())
    config["control"]["rr"] = 1
    with pytest.raises(quell.ConfigError) as e:
        quell.run_study(config)
    assert e.value.path == "control.rr" and "unknown field `rr`" in str(e.value)


def test_config_file_error_is_the_cli_message(quell_cli, tmp_path):
    config = json.loads(PAPER.read_text())
    config["simulation"]["horizon"] = -1
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(config))
    cli = subprocess.run(
        [quell_cli, "study", "--config", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert cli.returncode == 2
    with pytest.raises(quell.ConfigError) as e:
        quell.run_study(path)
    assert cli.stderr.strip() == f"error: {e.value}"
    assert e.value.path == "simulation.horizon"
    with pytest.raises(quell.ConfigError) as e:
        quell.Study(tmp_path / "missing.json")
    assert e.value.path == "." and "cannot read config" in str(e.value)


def test_bad_locations_and_config_types():
    study = quell.Study(PAPER)
    with pytest.raises(ValueError, match="^locations: "):
        study.design([4])
    with pytest.raises(TypeError, match="config"):
        quell.Study(42)


def test_the_python_example_runs():
    import subprocess
    import sys

    from conftest import ROOT

    script = ROOT / "docs" / "examples" / "python" / "paper.py"
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=True)
    lines = out.stdout.splitlines()
    assert lines[0].startswith("placement  J")
    assert lines[1].startswith("1          2.24  1.31      [7.2806, -13.6271, 15.8683, -0.3105]")
    assert lines[3].startswith("3          1.71  1.00      [12.3341, -3.4247, -1.1017, -11.5433]")
    assert "best: location 3" in out.stdout and "largest relative difference" in out.stdout
