"""SSP 1.0 parameter sets (.ssv) for the QualityRail FMU, read and checked against the
FMU's own modelDescription.xml before they are used.

    read_ssv(path, md) -> {variable name: value}

The file is read with fmpy's SSP reader, which validates it against the SSP 1.0
SystemStructureParameterValues schema; then every parameter must name a parameter
variable of the FMU (causality "parameter"), be a Real, carry the variable's unit (no
unit for a dimensionless variable) and lie within the variable's min/max where the
model description declares them. Anything else raises ParameterSetError with the file,
line and variable. A .toml parameter file is turned into an .ssv by `qualityrail
export-ssv` first (load_parameter_set), so both kinds go through the same checks.
"""

from __future__ import annotations

import math
import os
import subprocess
import tempfile

from fmpy.ssp.ssd import read_ssv as fmpy_read_ssv
from lxml import etree

SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"


class ParameterSetError(ValueError):
    """A parameter set that must not be used; the message names the file, line and variable."""


# The FMU's set-up parameters of its kinematic mode: not in a parameter file, so
# `qualityrail export-ssv` leaves them out (a set never resets the slip source).
SETUP_PARAMETERS = ("slip_source", "rolling_radius", "slip_relaxation_length")


def fmu_parameters(md) -> dict:
    """The FMU's parameter variables (causality "parameter") by name."""
    return {v.name: v for v in md.modelVariables if v.causality == "parameter"}


def coefficient_parameters(md) -> dict:
    """The FMU's parameters that a parameter file holds (all but SETUP_PARAMETERS), by name."""
    return {n: v for n, v in fmu_parameters(md).items() if n not in SETUP_PARAMETERS}


def _lines(path: str) -> dict[str, int]:
    """Line of each <ssv:Parameter> element by its name."""
    tree = etree.parse(path)
    return {p.get("name"): p.sourceline for p in tree.iter(f"{{{SSV_NS}}}Parameter")}


def read_ssv(path: str, md) -> dict[str, float]:
    """The values of the .ssv `path` by FMU variable name, checked (see the module doc)."""
    try:
        pset = fmpy_read_ssv(str(path), validate=True)
    except Exception as e:  # fmpy raises a plain Exception with the schema's messages
        raise ParameterSetError(f"{path}: not a valid SSP 1.0 parameter set: {e}") from None
    lines = _lines(str(path))
    known = fmu_parameters(md)
    values: dict[str, float] = {}
    for p in pset.parameters:
        where = f"{path}:{lines.get(p.name, '?')}"
        var = known.get(p.name)
        if var is None:
            raise ParameterSetError(f"{where}: unknown variable '{p.name}': not a parameter of the FMU {md.modelName}")
        if p.name in values:
            raise ParameterSetError(f"{where}: variable '{p.name}' is set twice")
        if p.type != "Real":
            raise ParameterSetError(f"{where}: variable '{p.name}' is a Real, the set gives a {p.type}")
        unit = p.unit or None
        if unit != (var.unit or None):
            want = f"'{var.unit}'" if var.unit else "none (dimensionless)"
            raise ParameterSetError(f"{where}: variable '{p.name}': unit '{unit or ''}' does not match the FMU's unit {want}")
        value = float(p.value)
        if not math.isfinite(value):
            raise ParameterSetError(f"{where}: variable '{p.name}': value {p.value} is not finite")
        lo = float(var.min) if var.min is not None else -math.inf
        hi = float(var.max) if var.max is not None else math.inf
        if not lo <= value <= hi:
            raise ParameterSetError(f"{where}: variable '{p.name}': value {value:g} is outside its range [{lo:g}, {hi:g}]")
        values[p.name] = value
    return values


def load_parameter_set(path: str, md, cli: str | None = None) -> dict[str, float]:
    """read_ssv for an .ssv; a .toml is converted by `qualityrail export-ssv` (the CLI at
    `cli`, default target/release/qualityrail), which also validates it, then read."""
    path = str(path)
    if path.endswith(".ssv"):
        return read_ssv(path, md)
    if not path.endswith(".toml"):
        raise ParameterSetError(f"{path}: neither .ssv nor .toml")
    cli = cli or os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "qualityrail")
    with tempfile.TemporaryDirectory(prefix="ssv-") as tmp:
        out = os.path.join(tmp, os.path.basename(path)[:-5] + ".ssv")
        r = subprocess.run([cli, "export-ssv", path, "--out", out], capture_output=True, text=True)
        if r.returncode != 0:
            raise ParameterSetError(r.stderr.strip() or f"{path}: export-ssv failed")
        return read_ssv(out, md)
