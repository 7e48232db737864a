"""The library's typed errors as Python exceptions: one base (AmbrotorError), a class per kind
(input, rotor file, design, simulation), the library's message and the variant's name, and for
a rotor file the file, line, column and key of the bad value (compared with where the test put
it in the text)."""
from pathlib import Path

import numpy as np
import pytest

import ambrotor as ab

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "examples" / "seed_rotor.toml"


def test_classes_share_one_base():
    for cls in (ab.InputError, ab.DesignError, ab.SimulationError, ab.NumericsError):
        assert issubclass(cls, ab.AmbrotorError)
    assert issubclass(ab.RotorFileError, ab.InputError)


def test_rotor_file_error_points_at_the_key(tmp_path):
    text = SEED.read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("youngs_modulus = ", "youngs_modulus = -", 1))
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("youngs_modulus"))
    with pytest.raises(ab.RotorFileError) as e:
        ab.Rotor.from_file(bad)
    err = e.value
    assert err.file == str(bad)
    assert err.line == line
    assert err.key.endswith("youngs_modulus")
    assert err.column >= 1 and err.reason
    assert str(err) == f"{err.file}:{err.line}:{err.column}: `{err.key}`: {err.reason}"
    assert err.variant == "Invalid"


def test_unreadable_file_has_no_line(tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(ab.RotorFileError) as e:
        ab.Rotor.from_file(missing)
    assert e.value.file == str(missing) and e.value.line is None and e.value.key is None
    assert e.value.variant == "Io" and "cannot read the rotor file" in str(e.value)


def test_a_bad_request_is_an_input_error_naming_the_variant():
    r = ab.Rotor.from_file(SEED)
    with pytest.raises(ab.InputError, match="speeds must increase") as e:
        r.campbell([3.0, 1.0])
    assert e.value.variant == "SpeedsNotIncreasing"
    with pytest.raises(ab.InputError) as e:
        r.campbell([0.0, float("nan")])
    assert e.value.variant == "SpeedsNotFinite"
    with pytest.raises(ab.InputError, match="unknown scenario") as e:
        r.simulate("spin", controller="pid")
    assert e.value.variant == "Scenario"
    with pytest.raises(ab.InputError):
        r.frf("nowhere_x", "nowhere_x", [10.0])


def test_a_statically_unstable_support_is_a_design_error(tmp_path):
    """A negative support stiffness on the free-free example: the rotor cannot stand (the
    library's Unstable / UnstableSupports), with the bearing named."""
    p = tmp_path / "soft.toml"
    p.write_text(SEED.read_text() + '\n[[bearing]]\nname = "soft"\nz = 0.1\nkxx = -1e5\nkyy = -1e5\n')
    r = ab.Rotor.from_file(p)
    with pytest.raises(ab.DesignError, match="statically unstable") as e:
        r.modes(0.0, 4)
    assert e.value.variant in ("Unstable", "UnstableSupports")
    assert "soft" in str(e.value)


def test_a_simulation_refused_before_it_runs_is_a_simulation_error():
    r = ab.Rotor.from_file(SEED)
    with pytest.raises(ab.SimulationError, match="the sample rate must be positive, got 0 Hz") as e:
        r.simulate("levitation", controller="pid", sample_rate_hz=0.0)
    # the signal chain (one type, in control) refuses it: SimError::Chain(ControllerError::SampleRate)
    assert e.value.variant == "Chain"
    assert np.isfinite(r.info().mass_kg)  # the rotor stays usable


def test_an_unrealisable_law_is_a_rotor_file_error_at_its_table():
    """A per-AMB transfer law whose input gain overflows: every key is valid, the control
    stage refuses the law when the file is read, at the line of its ``kind`` and its table."""
    text = (ROOT / "examples" / "compressor.toml").read_text()
    text += '\n[controller.amb.AMB2]\nkind = "transfer"\nnumerator = [1e300, 1e300]\ndenominator = [1.0, 1e10]\n'
    line = text.splitlines().index('kind = "transfer"') + 1
    with pytest.raises(ab.RotorFileError, match="cannot be realised") as e:
        ab.Rotor.from_toml(text, "c.toml")
    assert (e.value.file, e.value.line, e.value.key) == ("c.toml", line, "controller.amb.AMB2")
