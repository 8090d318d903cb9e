"""The property-based test over the valid inputs: inside the documented domain a run solves and
passes its checks or stops at a named limit; outside it, a documented one-line error."""

import collections
import json
import math
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

import granflow
from granflow import checks, limits
from granflow.errors import GranflowError, NoSolutionError, NumericalError
from granflow.problem import DEFAULT_INLET_VELOCITY

FAST = dict(top="radial", resolution=6)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "granflow", *args], capture_output=True, text=True, cwd=cwd)


# --------------------------------------------------------------------------------------------
# every valid input: a checked result or a documented error


def _fraction(low, high):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


VALID_INPUTS = st.fixed_dictionaries({
    "top": st.sampled_from(["flat", "radial"]),
    "theta_w": _fraction(5.0, 50.0),
    "phi": _fraction(15.0, 50.0),
    "phi_w_over_phi": _fraction(0.0, 1.3),  # about a quarter of the draws are fully rough walls
    "top_width": _fraction(0.5, 5.0),
    "outlet_over_top": _fraction(0.05, 0.5),
    "density": st.one_of(st.just(0.0), _fraction(500.0, 3000.0)),
    "surcharge": st.one_of(st.just(0.0), _fraction(100.0, 10_000.0)),
    "state": st.sampled_from(["discharge", "filling"]),
    "inlet_velocity": _fraction(0.01, 2.0),
    "resolution": st.integers(6, 10),
})
#: Inputs drawn inside the solvable domain of docs/solvable_domain.md (:func:`granflow.limits.documented_domain`):
#: the wedge's flat top, its angles, every wall friction and surcharge, both states.
DOMAIN_INPUTS = st.fixed_dictionaries({
    **VALID_INPUTS.wrapped_strategy.mapping,
    "top": st.just("flat"),
    "theta_w": _fraction(*limits.DOMAIN_THETA_W),
    "phi": _fraction(*limits.DOMAIN_PHI),
    "density": _fraction(500.0, 3000.0),
    "surcharge": st.one_of(st.just(0.0), _fraction(100.0, 10_000.0)),
    "resolution": st.just(limits.DOMAIN_MIN_RESOLUTION),
})


def _inputs(draw):
    """Valid inputs: the radial top is for the discharge state only, carries no surcharge and
    needs weight; a weightless material needs a surcharge; the filling state takes the default
    inlet velocity (anything else is a ParameterError by design)."""
    inputs = dict(draw)
    inputs["phi_w"] = inputs.pop("phi_w_over_phi") * inputs["phi"]
    inputs["outlet_width"] = inputs.pop("outlet_over_top") * inputs["top_width"]
    if inputs["top"] == "radial":
        inputs.update(state="discharge", surcharge=0.0, density=inputs["density"] or 1500.0)
    if inputs["density"] == 0.0 and inputs["surcharge"] == 0.0:
        inputs["surcharge"] = 1000.0
    if inputs["state"] == "filling":
        inputs["inlet_velocity"] = DEFAULT_INLET_VELOCITY
    return inputs


#: CPU seconds one example may take.  With the compiled core the slowest drawn example takes
#: under 1 s; before it, 8 s (theta_w = 5, a weightless run under a surcharge: 46 regions,
#: 31 000 nodes at resolution 6).  A fully rough free surface at resolution 12 traces its corner
#: region on a seed 8 times finer (1.5-5 s).  A weak-line case that fails after refining its
#: regions' seeds to the cap of 768 intervals (hopper: granflow.silo.vertices._refine_after) takes
#: 16-24 CPU s (phi = 45, theta_w = 14.78: region 20 folds at every refinement); 20 s before them.
CPU_SECONDS_PER_EXAMPLE = 45.0
#: Share of the examples inside the documented domain that must solve (and at least 5), so that
#: the test cannot pass with a solver that fails everywhere (or stops at a limit everywhere);
#: hypothesis favours the domain's edges, where the named limits lie (8 of 22 examples inside
#: stopped at one in a whole-suite run; the draws inside varied from 14 to 22 between runs, and
#: the known failures among them from 0 to 3).
MIN_INSIDE_SHARE = 0.3


@pytest.fixture(scope="module")
def compiled():
    """Solve once before any example is timed: the first solve of a process may compile the
    kernels (tens of seconds without numba's on-disk cache)."""
    granflow.solve_hopper(**FAST)
    granflow.solve_hopper(surcharge=1000.0, resolution=12)


def _check_solved(result, inputs):
    """A complete, finite, checked result: traction continuous on every line, wall friction on
    every loaded wall row."""
    for name, values in {**result.field, **result.wall}.items():
        if np.asarray(values).dtype.kind == "f":
            assert np.all(np.isfinite(values)), name
    json.dumps(result.summary, allow_nan=False)
    assert result.status == 0 and result.summary["nodes"] == result.field["x"].size > 0
    assert np.all(result.field["p"] >= 0.0) and np.all(result.wall["sigma_n"] >= 0.0)
    lines = result.summary["discontinuities"]
    assert all(f"disc{k}_x" in result.field for k in range(1, len(lines) + 1))
    for k in range(1, len(lines) + 1):
        normal, shear = checks.traction_jumps(result, k)
        assert normal < 1e-8 and shear < 1e-8, (k, normal, shear)
    phi_w = min(inputs["phi_w"], inputs["phi"])
    if result.solution.regions[0].structure == "top_state_to_wall":
        # the wall in the top region's domain of determinacy: its friction is mobilised up to tan(phi_w)
        friction = checks.wall_friction_ratio(result)
        assert np.all((friction >= 0.0) & (friction <= math.tan(math.radians(phi_w)) * (1.0 + 1e-9)))
        return
    np.testing.assert_allclose(checks.wall_friction_ratio(result), math.tan(math.radians(phi_w)), rtol=1e-9,
                               atol=1e-15)  # a smooth wall (phi_w = 0) carries round-off shear


def test_every_valid_input_gives_a_checked_result_or_a_documented_error(compiled):
    """Inside the documented domain (:func:`granflow.limits.documented_domain`) a run must solve
    and pass its checks, or stop at a named physical limit (an error whose ``limit`` is set), or
    be one of the known solver failures of docs/solvable_domain.md (one-line errors, counted);
    outside it, it solves or stops with a documented one-line error.  At least ``MIN_INSIDE_SHARE`` of the examples
    inside solve, so a solver that fails everywhere fails this test."""
    inside = []

    # derandomize: the same examples on every machine; no shrinking (a shrink of slow examples
    # takes minutes, and the unshrunk failing example is reproducible as it is).  The time bound
    # is on the CPU time of the example, not hypothesis' wall-clock deadline: on a machine shared
    # by several test runs the wall time of the same example varied from 7 to 88 s.
    @settings(max_examples=40, deadline=None, derandomize=True, database=None,
              phases=[Phase.explicit, Phase.generate], suppress_health_check=[HealthCheck.too_slow])
    @given(st.one_of(DOMAIN_INPUTS, DOMAIN_INPUTS, VALID_INPUTS))
    def check(draw):
        inputs = _inputs(draw)
        limit = limits.documented_domain(inputs)
        inside.append(limit)
        start = time.process_time()
        try:
            result = granflow.solve_hopper(**inputs)
        except GranflowError as exc:
            assert time.process_time() - start < CPU_SECONDS_PER_EXAMPLE, inputs
            named = getattr(exc, "limit", None)
            if limit is None:
                # a named limit, or a solver failure inside the domain: one of the documented known
                # failures (counted below)
                inside[-1] = "limit inside" if named else f"failed inside: {exc!r} for {inputs}"
            event(f"outside ({limit}): {type(exc).__name__}" if limit else f"named limit {named}")
            # valid input is never rejected, except where no radial field exists
            assert isinstance(exc, (NumericalError, NoSolutionError)), exc
            assert str(exc) and "\n" not in str(exc)
            return
        assert time.process_time() - start < CPU_SECONDS_PER_EXAMPLE, inputs
        event("solved inside" if limit is None else "solved outside")
        _check_solved(result, inputs)
        if limit is None:
            inside[-1] = "solved inside"

    check()
    failed = [outcome for outcome in inside if outcome.startswith("failed inside")]
    in_domain = len(failed) + inside.count("solved inside") + inside.count("limit inside")
    assert inside.count("solved inside") >= max(5, MIN_INSIDE_SHARE * in_domain), collections.Counter(inside)
    # The known solver failures of docs/solvable_domain.md inside the domain (0.8 % of the random
    # sample's runs, 7.5 % before the refined seeds) are counted, not failures: hypothesis draws
    # the domain's edges (theta_w = 10 and 40, phi_w = 0, narrow outlets), where they cluster
    # (with the graded seeds alone their count varied from 1 to 6 of 22 between runs of the
    # whole suite; 0 to 3 now).  The random sample of docs/solvable_domain.md measures them; every one
    # is still a one-line NumericalError (asserted above).
    print(f"{len(failed)} known solver failure(s) among {in_domain} draws inside the domain")


