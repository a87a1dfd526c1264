"""Strategies and criteria written in Python; the GIL, Ctrl-C, exceptions."""

import _thread
import json
import random
import threading
import time

import numpy as np
import pytest

import quell
from conftest import EXAMPLES, PAPER

SIX = EXAMPLES / "six-mass-two-actuators.json"


class RandomTen:
    """A random search of 10 distinct placements, 5 per batch."""

    name = "random_ten"

    def __init__(self, seed):
        self.rng = random.Random(seed)
        self.asked = []
        self.told = []

    def ask(self, space):
        if len(self.asked) >= 10:
            return None
        batch = []
        while len(batch) < 5:
            p = space.unrank(self.rng.randrange(space.size))
            if p not in self.asked and p not in batch:
                batch.append(p)
        self.asked.extend(batch)
        return batch

    def tell(self, results):
        self.told.extend(results)


def test_a_python_strategy_gives_the_expected_evaluations():
    study = quell.Study(SIX)
    strategy = RandomTen(7)
    results = study.run(strategy)
    assert results["search"]["strategy"] == "random_ten"
    assert results["search"]["termination"] == "exhausted"
    assert results["search"]["unique_evaluations"] == 10
    cand = study.candidates
    expected = {}
    for p in strategy.asked:
        locations = [cand[i] for i in p]
        expected[tuple(locations)] = study.design(locations).cost
    got = {tuple(e["locations"]): e["cost"] for e in results["evaluated"]}
    assert got == expected
    best = min(expected, key=expected.get)
    assert results["best"]["locations"] == list(best)
    # tell saw each placement with its cost, in the order asked.
    assert [p for p, _ in strategy.told] == strategy.asked
    assert [c for _, c in strategy.told] == [expected[tuple(cand[i] for i in p)] for p in strategy.asked]


def test_a_python_criterion_twice_the_quadratic_cost():
    config = json.loads(SIX.read_text())
    config["criteria"] = ["quadratic_cost"]
    study = quell.Study(config)
    seen = []

    def twice(d):
        seen.append(d.samples)
        x0 = d.initial_state
        return 2.0 * float(x0 @ d.p @ x0)

    study.add_criterion("twice_quadratic", twice)
    results = study.run()
    assert results["evaluated"]
    for e in results["evaluated"]:
        qc = e["criteria"]["quadratic_cost"]
        assert abs(e["criteria"]["twice_quadratic"] - 2 * qc) <= 1e-12 * qc
        p = study.design(e["locations"]).p
        x0 = np.array(config["simulation"]["initial_state"], dtype=float)
        assert abs(qc - x0 @ p @ x0) <= 1e-12 * qc
    assert set(seen) == {2500}
    d = study.design([1, 7])
    assert d.criteria["twice_quadratic"] == pytest.approx(2 * d.criteria["quadratic_cost"], rel=1e-12)


def test_a_python_criterion_can_rank_and_maximise():
    study = quell.Study(PAPER)
    study.add_criterion("minus_k0", lambda d: -d.k[0, 0], sense="maximise", rank=True)
    results = study.run()
    assert results["criterion"] == "minus_k0" and results["sense"] == "maximise"
    ks = {e["locations"][0]: e["cost"] for e in results["evaluated"]}
    assert results["best"]["locations"] == [max(ks, key=ks.get)]
    assert ks[3] == pytest.approx(-12.3341, abs=5e-5)


class Boom(Exception):
    pass


def test_an_exception_in_a_criterion_surfaces_and_nothing_is_written(tmp_path):
    study = quell.Study(SIX)

    def fails(d):
        raise Boom("inside the criterion")

    study.add_criterion("fails", fails)
    with pytest.raises(Boom, match="inside the criterion"):
        study.run(out=tmp_path / "out")
    assert not (tmp_path / "out").exists()
    with pytest.raises(Boom):
        study.design([1, 2])
    # The exception does not stay behind: a study without the failure runs.
    assert quell.Study(SIX).run()["best"] is not None


def test_an_exception_in_a_strategy_surfaces():
    class Broken:
        def ask(self, space):
            raise Boom("ask")

        def tell(self, results):
            pass

    with pytest.raises(Boom, match="ask"):
        quell.Study(PAPER).run(Broken())

    class BadPlacement(Broken):
        def ask(self, space):
            return [[0, 0]]

    with pytest.raises(ValueError, match="placement"):
        quell.Study(SIX).run(BadPlacement())

    class AskOnly:
        def ask(self, space):
            return None

    with pytest.raises(ValueError, match=r"strategy: has no method tell\(\)"):
        quell.Study(PAPER).run(AskOnly())
    with pytest.raises(ValueError, match=r"strategy: has no method ask\(\)"):
        quell.Study(PAPER).run(object())


def long_study():
    """Exhaustive 3 of 20 on a 20-mass chain: 1 140 placements of 40 states, tens of seconds."""
    n = 20
    return {
        "plant": {
            "chain": {
                "masses": [1.0] * n,
                "stiffness": [1000.0] * (n + 1),
                "damping": [0.5] * (n + 1),
            }
        },
        "actuators": {"candidates": list(range(1, n + 1)), "count": 3},
        "control": {"dt": 1e-3, "q": 1, "r": 0.01},
        "simulation": {"horizon": 10.0, "initial_state": [1e-3] + [0.0] * (2 * n - 1)},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
    }


def test_ctrl_c_stops_a_long_study_between_batches():
    study = quell.Study(long_study())
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            study.run()
    finally:
        timer.cancel()
    # One batch of 256 placements at most after the signal.
    assert time.perf_counter() - start < 15


def test_the_gil_is_released_while_a_study_runs():
    # 60 placements of the long study, in a thread; Python work goes on meanwhile.
    config = long_study()
    config["search"] = {"strategy": "random", "samples": 60, "seed": 1}
    study = quell.Study(config)
    done = threading.Event()
    results = []
    thread = threading.Thread(target=lambda: (results.append(study.run()), done.set()))
    thread.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0)
    thread.join()
    assert results[0]["search"]["unique_evaluations"] == 60
    # With the GIL held for the whole run this loop would get a tick or two
    # (before and after); on a loaded 2-core machine it got 801 of them.
    assert ticks > 100
