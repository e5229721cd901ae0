"""The package's public surface: a short ``__all__`` loaded on first use, nothing heavy at import."""

import subprocess
import sys

import veloce_pin


def test_import_loads_nothing_heavy():
    code = ("import sys, veloce_pin; heavy = [m for m in ('numpy', 'scipy', 'casadi', 'pinocchio', 'matplotlib') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "", f"import veloce_pin loaded {out}"


def test_every_public_name_resolves_and_is_documented():
    assert 20 <= len(veloce_pin.__all__) <= 40
    for name in veloce_pin.__all__:
        obj = getattr(veloce_pin, name)
        assert (obj.__doc__ or "").strip(), f"veloce_pin.{name} has no docstring"
    assert set(veloce_pin.__all__) <= set(dir(veloce_pin))


def test_unknown_name_is_an_attribute_error():
    try:
        veloce_pin.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("veloce_pin.no_such_name did not raise AttributeError")
