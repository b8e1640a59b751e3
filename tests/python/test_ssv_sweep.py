"""SSP parameter sets (qualityrail export-ssv, examples/ssv_params.py) and the capacity
sweep over them (examples/shunting_sweep.py). All parameter values are synthetic."""

import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssv as fmpy_read_ssv

from conftest import build_fmu

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
sys.path.insert(0, str(EXAMPLES))

import shunting_model as sm  # noqa: E402
import shunting_sweep as sw  # noqa: E402
import ssv_params  # noqa: E402


@pytest.fixture(scope="module")
def other_toml(root, tmp_path_factory):
    """data/default.toml with other dry and wet peak friction (synthetic)."""
    text = (root / "data" / "default.toml").read_text()
    text = text.replace("at_reference = 0.60", "at_reference = 0.55").replace("at_reference = 0.40", "at_reference = 0.36")
    path = tmp_path_factory.mktemp("p") / "other.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def other_ssv(cli, other_toml):
    out = other_toml.with_suffix(".ssv")
    subprocess.run([str(cli), "export-ssv", str(other_toml), "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    return out


def test_ssv_is_valid_ssp_and_names_every_fmu_parameter(other_ssv, fmu_path):
    md = read_model_description(str(fmu_path))
    pset = fmpy_read_ssv(str(other_ssv), validate=True)  # SSP 1.0 schema
    names = [p.name for p in pset.parameters]
    assert sorted(names) == sorted(ssv_params.coefficient_parameters(md))
    assert set(ssv_params.SETUP_PARAMETERS) <= set(ssv_params.fmu_parameters(md))
    values = ssv_params.read_ssv(str(other_ssv), md)
    assert values["dry.y1.at_reference"] == 0.55 and values["reference.load_N"] == 25500.0
    units = {p.name: p.unit for p in pset.parameters}
    assert units["reference.load_N"] == "N" and units["dry.y1.at_reference"] is None


def test_ssv_on_the_default_fmu_gives_the_packed_fmus_forces(root, fmu_path, other_toml, other_ssv, tmp_path):
    packed = build_fmu(root, other_toml, tmp_path / "other.fmu")
    md = read_model_description(str(fmu_path))
    run = sm.Run(wagons=4, gradient=0.01, wetness=1.0, time_limit_s=6.0)
    with sm.Rig(str(fmu_path)) as rig:
        plain = rig.simulate(run, record=True).history
        rig.set_params(ssv_params.read_ssv(str(other_ssv), md))
        applied = rig.simulate(run, record=True).history
    with sm.Rig(str(packed)) as rig:
        want = rig.simulate(run, record=True).history
    for k in ("force_front", "force_rear", "slip_rear", "v"):
        assert np.array_equal(applied[k], want[k]), k
    assert not np.array_equal(plain["force_rear"], want["force_rear"])  # the set matters


def _edit(src: pathlib.Path, dst: pathlib.Path, old: str, new: str) -> pathlib.Path:
    text = src.read_text()
    assert old in text
    dst.write_text(text.replace(old, new, 1))
    return dst


def test_bad_sets_are_refused_naming_the_variable(other_ssv, fmu_path, tmp_path):
    md = read_model_description(str(fmu_path))
    bad = _edit(other_ssv, tmp_path / "unknown.ssv", 'name="dry.y1.at_reference"', 'name="dry.y1.at_referenze"')
    with pytest.raises(ssv_params.ParameterSetError, match=r"unknown\.ssv:\d+: unknown variable 'dry\.y1\.at_referenze'"):
        ssv_params.read_ssv(str(bad), md)
    bad = _edit(other_ssv, tmp_path / "unit.ssv", 'value="25500" unit="N"', 'value="25.5" unit="kN"')
    with pytest.raises(ssv_params.ParameterSetError, match=r"'reference\.load_N': unit 'kN' does not match the FMU's unit 'N'"):
        ssv_params.read_ssv(str(bad), md)
    # The coefficients' physical bounds are declared (a friction coefficient >= 0).
    bad = _edit(other_ssv, tmp_path / "range.ssv", 'value="0.55"', 'value="-0.55"')
    with pytest.raises(ssv_params.ParameterSetError,
                       match=r"range\.ssv:\d+: variable 'dry\.y1\.at_reference': value -0\.55 is outside its range \[0, inf\]"):
        ssv_params.read_ssv(str(bad), md)
    bad = _edit(other_ssv, tmp_path / "fraction.ssv", 'name="effects.sliding_velocity.drop_dry">\n      <ssv:Real value="0"',
                'name="effects.sliding_velocity.drop_dry">\n      <ssv:Real value="1.5"')
    with pytest.raises(ssv_params.ParameterSetError, match=r"'effects\.sliding_velocity\.drop_dry': value 1\.5 is outside its range \[0, 1\]"):
        ssv_params.read_ssv(str(bad), md)
    # Not schema-valid: refused by fmpy's reader with the schema's message.
    bad = _edit(other_ssv, tmp_path / "schema.ssv", 'version="1.0"', 'version="2.0"')
    with pytest.raises(ssv_params.ParameterSetError, match="not a valid SSP 1.0 parameter set"):
        ssv_params.read_ssv(str(bad), read_model_description(str(fmu_path)))


def test_sweep_skips_bad_sets_and_dask_equals_serial(other_ssv, fmu_path, tmp_path):
    folder = tmp_path / "sets"
    folder.mkdir()
    (folder / "a_other.ssv").write_text(other_ssv.read_text())
    _edit(other_ssv, folder / "b_negative.ssv", 'name="wet.y1.at_reference">\n      <ssv:Real value="0.36"',
          'name="wet.y1.at_reference">\n      <ssv:Real value="-0.36"')
    _edit(other_ssv, folder / "c_unknown.ssv", 'name="wet.x1.load_c1"', 'name="wet.x1.load"')
    (folder / "d_default.ssv").write_text(other_ssv.read_text().replace('value="0.55"', 'value="0.6"'))
    # Within every declared bound but invalid as a whole: a peak slip of 0.
    _edit(other_ssv, folder / "e_zero_slip.ssv", 'name="wet.x1.at_reference">\n      <ssv:Real value="0.12"',
          'name="wet.x1.at_reference">\n      <ssv:Real value="0"')
    sets, rejected = sw.load_sets(str(folder), str(fmu_path))
    assert [n for n, _ in sets] == ["a_other.ssv", "d_default.ssv"]
    assert [pathlib.Path(r.path).name for r in rejected] == ["b_negative.ssv", "c_unknown.ssv", "e_zero_slip.ssv"]
    assert "'wet.y1.at_reference': value -0.36 is outside its range" in rejected[0].reason
    assert "'wet.x1.load'" in rejected[1].reason
    assert "refuses the set" in rejected[2].reason
    cases = [sm.Run(wetness=w, gradient=0.02, time_limit_s=10.0) for w in (0.0, 1.0)]
    serial, n_serial = sw.serial_sweep(str(fmu_path), sets, cases)
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        on_dask, n_dask = sw.dask_sweep(str(fmu_path), sets, cases, client, progress=False)
    assert np.array_equal(serial, on_dask) and n_serial == n_dask
    assert serial[0, 0] <= serial[1, 0]  # lower dry peak friction: not more wagons
    assert sw.bands(serial).shape == (3, 2)


def test_fmu_refuses_a_coefficient_outside_its_declared_range(fmu_path, tmp_path, capfd):
    """fmi2SetReal of a coefficient below its declared min (a negative peak friction) is
    fmi2Error, and the log names the variable; a value inside is accepted."""
    from fmpy import extract
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(fmu_path))
    var = {v.name: v for v in md.modelVariables}["dry.y1.at_reference"]
    assert float(var.min) == 0.0 and var.max is None
    unzip = extract(str(fmu_path), unzipdir=str(tmp_path / "unzip"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="QualityRail", instanceName="bounds")
    fmu.instantiate(loggingOn=True)
    fmu.setReal([var.valueReference], [0.5])
    with pytest.raises(FMICallException):
        fmu.setReal([var.valueReference], [-0.5])
    assert "dry.y1.at_reference" in capfd.readouterr().out
    fmu.freeInstance()
