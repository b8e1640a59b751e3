"""The capacity table over a folder of parameter sets, on dask.distributed: how the
uncertainty of the fitted tyre parameters carries over to the number of wagons started.

One task is one (parameter set, case) pair: the capacity search of shunting_model for
that case with that set applied to the FMU. The FMU travels as bytes (scattered once to
every worker); each worker process unpacks it into its own temporary folder the first
time it sees those bytes and keeps one Rig for them, so no shared file system is needed.
The simulation is deterministic, so the result of a task does not depend on where it
runs: the sweep gives the same counts as a serial run (serial_sweep) for the same inputs.

Parameter sets are read with ssv_params (.ssv, or .toml through `qualityrail export-ssv`)
and then applied once to an FMU instance up to the end of its initialisation, where the
model checks the set as a whole; a set that fails either check is reported and skipped.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import shunting_model as sm  # noqa: E402
import ssv_params  # noqa: E402

PERCENTILES = (5, 50, 95)


@dataclass
class Rejected:
    path: str
    reason: str


def model_check(rig: sm.Rig, params: dict[str, float]) -> None:
    """Applies `params` to the rig's instances through the end of their initialisation
    (where the FMU validates the whole set); raises ParameterSetError."""
    rig.set_params(params)
    try:
        radius = sm.Vehicle().wheel_radius_m
        rig.front.start(18e3, 1.0, 0.0, radius, omega=1.0 / radius)
        rig.rear.start(18e3, 1.0, 0.0, radius, omega=1.0 / radius)
    except Exception as e:  # fmpy's FMICallException: the FMU logged the reason
        raise ssv_params.ParameterSetError(f"the FMU refuses the set at initialisation ({e}); "
                                           "its log above names the parameter") from None
    finally:
        rig.set_params(None)


def load_sets(folder: str, fmu_path: str, cli: str | None = None):
    """The usable parameter sets of `folder` (*.ssv, *.toml, sorted by name) as
    [(file name, {variable: value})] and the rejected ones as [Rejected]."""
    names = sorted(n for n in os.listdir(folder) if n.endswith((".ssv", ".toml")))
    if not names:
        raise ssv_params.ParameterSetError(f"{folder}: no .ssv or .toml parameter sets")
    md = sm.read_model_description(fmu_path)
    good, bad = [], []
    with sm.Rig(fmu_path) as rig:
        for n in names:
            path = os.path.join(folder, n)
            try:
                params = ssv_params.load_parameter_set(path, md, cli)
                model_check(rig, params)
                good.append((n, params))
            except ssv_params.ParameterSetError as e:
                bad.append(Rejected(path, str(e)))
    return good, bad


# ---- worker side ---------------------------------------------------------------------

_rigs: dict[str, sm.Rig] = {}


def _rig_for(digest: str, fmu_bytes: bytes) -> sm.Rig:
    """This process's Rig for the FMU with SHA-256 `digest`, unpacked from its bytes once."""
    rig = _rigs.get(digest)
    if rig is None:
        tmp = tempfile.mkdtemp(prefix="shunting-fmu-")
        path = os.path.join(tmp, "QualityRail.fmu")
        with open(path, "wb") as f:
            f.write(fmu_bytes)
        rig = _rigs[digest] = sm.Rig(path)
        shutil.rmtree(tmp, ignore_errors=True)  # the Rig has its own unpacked copy
    return rig


def capacity_task(digest: str, fmu_bytes: bytes, params: dict[str, float], case: sm.Run) -> tuple[int, int]:
    """(capacity in wagons, co-simulations run) of `case` with the set `params`."""
    rig = _rig_for(digest, fmu_bytes)
    rig.set_params(params)
    cap = sm.capacity(rig, case)
    return cap.wagons, len(cap.tried)


# ---- client side ---------------------------------------------------------------------

def serial_sweep(fmu_path: str, sets, cases) -> tuple[np.ndarray, int]:
    """Capacities [set, case] and the number of co-simulations, in this process."""
    out = np.zeros((len(sets), len(cases)), dtype=int)
    sims = 0
    with sm.Rig(fmu_path) as rig:
        for i, (_, params) in enumerate(sets):
            rig.set_params(params)
            for j, case in enumerate(cases):
                cap = sm.capacity(rig, case)
                out[i, j] = cap.wagons
                sims += len(cap.tried)
    return out, sims


def dask_sweep(fmu_path: str, sets, cases, client, progress: bool = True) -> tuple[np.ndarray, int]:
    """Capacities [set, case] and the number of co-simulations, on the Dask `client`."""
    from distributed import as_completed

    with open(fmu_path, "rb") as f:
        fmu_bytes = f.read()
    digest = hashlib.sha256(fmu_bytes).hexdigest()
    fmu_future = client.scatter(fmu_bytes, broadcast=True)
    # Longest cases first (dry, level) so that the workers finish together.
    order = sorted(range(len(cases)), key=lambda j: (cases[j].wetness, cases[j].gradient))
    futures = {}
    for i, (_, params) in enumerate(sets):
        for j in order:
            fut = client.submit(capacity_task, digest, fmu_future, params, cases[j], pure=False)
            futures[fut] = (i, j)
    out = np.zeros((len(sets), len(cases)), dtype=int)
    sims = 0
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(futures), unit="case", desc="capacity sweep", file=sys.stderr)
    for fut in as_completed(futures):
        i, j = futures[fut]
        out[i, j], n = fut.result()
        sims += n
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return out, sims


def bands(counts: np.ndarray) -> np.ndarray:
    """5th, 50th, 95th percentiles over the sets (axis 0) of the counts, as counts that
    occur (empirical quantiles, numpy's inverted_cdf): [3, case]."""
    return np.percentile(counts, PERCENTILES, axis=0, method="inverted_cdf").astype(int)
