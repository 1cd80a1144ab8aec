"""The Python API runs the solvers with one BLAS thread, whatever the caller's environment (issue 18).

Checked in a fresh interpreter without OPENBLAS_NUM_THREADS or
OMP_NUM_THREADS, where numpy's OpenBLAS starts one thread per CPU: inside
a public entry point the BLAS pool has one thread, afterwards the caller's
count is back.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import asymrotor_cli
from asymrotor_cli.solvers.blas_threads import is_limited

#: The facade's numerical entry points (each decorated with one_blas_thread).
NUMERICAL = ("find_roots", "dense_roots", "find_periodic_roots", "floquet_exponents", "eig_roots", "sweep",
             "threshold", "parameter_threshold", "diameter_scan", "forced_response", "mode_shapes",
             "undamped_critical_speeds", "critical_speed_map", "critical_speed_table", "stability_map",
             "rotor_report")

PROBE = """
import json
import numpy as np
from threadpoolctl import threadpool_info
import asymrotor_cli
from asymrotor_cli.solvers.blas_threads import one_blas_thread

def blas_threads():
    return max(p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas")

seen = {}
original = np.linalg.solve
def solve(*args, **kwargs):  # the chain's solves: record the pool size while the API runs
    seen.setdefault("inside_api", blas_threads())
    return original(*args, **kwargs)
before = blas_threads()
nested = one_blas_thread(lambda: [blas_threads(), one_blas_thread(blas_threads)(), blas_threads()])()
from asymrotor_cli.solvers import dense_eigenproblem
dense_eigenproblem.np.linalg.solve = solve
model = asymrotor_cli.load_rotor("rotors/bones_hannam.yaml")
roots = asymrotor_cli.dense_roots(model, 300.0)
print(json.dumps({"before": before, "nested": nested, "after": blas_threads(), "roots": len(roots), **seen}))
"""


def test_every_numerical_entry_point_limits_blas():
    assert [name for name in NUMERICAL if not is_limited(getattr(asymrotor_cli, name))] == []


def test_inside_the_api_blas_has_one_thread_and_the_callers_count_comes_back():
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, timeout=120,
                          cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout.strip().splitlines()[-1])
    if found["before"] < 2:
        pytest.skip(f"OpenBLAS starts {found['before']} thread here: nothing to limit")
    assert found["nested"] == [1, 1, 1]
    assert found["after"] == found["before"]
    assert found["roots"] > 0
    if "inside_api" in found:  # the dense path solved a linear system through numpy
        assert found["inside_api"] == 1
