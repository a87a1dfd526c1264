"""An fe_model from NumPy and scipy.sparse arrays = the same model from .mtx files."""

import json

import numpy as np
import pytest
import scipy.io
import scipy.sparse

import quell
from conftest import EXAMPLES

MEMBRANE = EXAMPLES / "membrane-fe-model.json"


def matrices():
    folder = EXAMPLES / "membrane"
    return {name: scipy.io.mmread(folder / f"{f}.mtx") for name, f in
            [("mass", "M"), ("stiffness", "K"), ("influence", "F")]}


def array_config():
    config = json.loads(MEMBRANE.read_text())
    for field in ("mass", "stiffness", "influence"):
        del config["plant"]["fe_model"][field]
    return config


def without_config(results):
    results = dict(results)
    del results["config"]
    return results


@pytest.mark.parametrize("fmt", ["csr", "csc", "coo", "lil", "dok", "bsr", "dia"])
def test_sparse_arrays_of_any_format_equal_the_files(fmt):
    reference = quell.run_study(MEMBRANE)
    m = {k: scipy.sparse.coo_array(v).asformat(fmt) for k, v in matrices().items()}
    study = quell.Study(array_config(), **m)
    assert without_config(study.run()) == without_config(reference)


def test_dense_arrays_and_matrix_classes_equal_the_files():
    reference = quell.Study(MEMBRANE).design([1, 2])
    m = matrices()
    dense = {"mass": scipy.sparse.csr_matrix(m["mass"]),
             "stiffness": scipy.sparse.csc_matrix(m["stiffness"]),
             "influence": np.asarray(scipy.sparse.coo_array(m["influence"]).todense())}
    d = quell.Study(array_config(), **dense).design([1, 2])
    assert np.array_equal(d.k, reference.k) and d.cost == reference.cost


def test_bad_arrays_raise_value_error_naming_the_argument():
    m = matrices()
    bad = scipy.sparse.csr_array(m["mass"]).copy()
    bad.data[3] = np.nan
    with pytest.raises(ValueError, match="^mass: entry 3 is not finite"):
        quell.Study(array_config(), mass=bad, stiffness=m["stiffness"], influence=m["influence"])
    with pytest.raises(ValueError, match="^influence: must be a 2-D array"):
        quell.Study(array_config(), mass=m["mass"], stiffness=m["stiffness"], influence=np.ones(625))
    # A wrong size is the config's error, named as for a file.
    with pytest.raises(quell.ConfigError) as e:
        quell.Study(array_config(), mass=m["mass"], stiffness=scipy.sparse.eye(3), influence=m["influence"])
    assert e.value.path == "plant.fe_model.stiffness"
    assert "<stiffness array>" in str(e.value)
    with pytest.raises(quell.ConfigError) as e:
        quell.Study(EXAMPLES / "paper.json", mass=m["mass"])
    assert e.value.path == "plant"
