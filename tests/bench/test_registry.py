from __future__ import annotations

import numpy as np
import pytest

from wbcomp.bench import (
    BenchCase,
    BenchContext,
    Unavailable,
    Workload,
    run_benchmarks,
    select_cases,
    summarize,
    time_calls,
)
from wbcomp.bench.report import format_table
from wbcomp.exceptions import NameLookupError, ParameterError


def test_time_calls_runs_warmup_then_timed_calls_in_order():
    seen: list[int] = []
    samples = time_calls(seen.append, repeat=4, warmup=2)
    assert seen == [0, 1, 2, 3, 4, 5]
    assert samples.shape == (4,) and samples.dtype == np.int64 and (samples >= 0).all()
    with pytest.raises(ParameterError):
        time_calls(seen.append, repeat=0, warmup=0)


def test_summarize_statistics():
    s = summarize(np.array([1000, 2000, 3000, 4000, 100000]))
    assert s.n == 5
    assert s.median == pytest.approx(3e-6)
    assert s.min == pytest.approx(1e-6) and s.max == pytest.approx(1e-4)
    assert s.median <= s.p99 <= s.max
    with pytest.raises(ParameterError):
        summarize(np.array([]))


def test_plan_caps_and_defaults():
    case = BenchCase("x.y", "t", lambda ctx, n: Workload(lambda i: None), repeat=100)
    assert case.plan() == (100, 10)
    assert case.plan(3) == (3, 3)  # warm-up never exceeds a small --repeat
    capped = BenchCase("x.z", "t", lambda ctx, n: Workload(lambda i: None), 1, 0, max_repeat=1)
    assert capped.plan(50) == (1, 0)
    with pytest.raises(ParameterError):
        BenchCase("nodot", "t", lambda ctx, n: Workload(lambda i: None))


def test_select_cases_by_name_group_and_glob():
    assert [c.name for c in select_cases(["ik.placo"])] == ["ik.placo"]
    assert {c.name for c in select_cases(["ik"])} == {"ik.placo", "ik.pink"}
    assert {c.name for c in select_cases(["sim.*mujoco*"])} == {"sim.mujoco", "sim.mujoco_stand"}
    assert {c.name for c in select_cases(["*mujoco*"])} == {
        "sim.mujoco",
        "sim.mujoco_stand",
        "e2e.walk_uneven_mujoco",
    }
    with pytest.raises(NameLookupError):
        select_cases(["nope"])


def test_unavailable_and_failing_cases_are_reported_not_raised():
    def missing(ctx, n):
        raise Unavailable("needs the moon")

    def broken(ctx, n):
        return Workload(lambda i: 1 / 0)

    calls = []

    def fine(ctx, n):
        calls.append(n)
        return Workload(lambda i: None, sim_time=0.004, info={"k": np.int64(3)})

    cases = [
        BenchCase("t.missing", "m", missing),
        BenchCase("t.broken", "b", broken, repeat=5),
        BenchCase("t.fine", "f", fine, repeat=5, warmup=2),
    ]
    report = run_benchmarks(cases=cases)
    res = report.by_name
    assert res["t.missing"].status == "unavailable" and res["t.missing"].reason == "needs the moon"
    assert res["t.broken"].status == "error" and "ZeroDivisionError" in res["t.broken"].reason
    assert res["t.fine"].ok and res["t.fine"].repeat == 5 and calls == [7]
    assert res["t.fine"].real_time_factor is not None
    assert report.failed == ["t.broken"]
    d = report.as_dict()
    assert d["cases"][2]["info"] == {"k": 3}
    text = format_table(report)
    assert "needs the moon" in text and "t.fine" in text


def test_context_caches_fixtures_and_their_failures():
    ctx = BenchContext()
    built = []

    def build():
        built.append(1)
        raise Unavailable("no")

    for _ in range(2):
        with pytest.raises(Unavailable):
            ctx.cached("k", build)
    assert built == [1]
    assert ctx.cached("j", lambda: [1]) is ctx.cached("j", lambda: [2])
