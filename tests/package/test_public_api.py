import subprocess
import sys

import wbcomp


def test_all_is_sorted_and_resolves():
    assert wbcomp.__all__ == sorted(wbcomp.__all__)
    for name in wbcomp.__all__:
        assert getattr(wbcomp, name) is not None, name


def test_the_top_level_is_about_two_dozen_names():
    assert 20 <= len(wbcomp.__all__) <= 30, len(wbcomp.__all__)
    assert wbcomp.COMPLIANCE_PRESETS is wbcomp.control.PRESETS


def test_unknown_attribute_raises_attribute_error():
    try:
        wbcomp.does_not_exist  # noqa: B018
    except AttributeError as exc:
        assert "does_not_exist" in str(exc)
    else:
        raise AssertionError("expected AttributeError")


def test_control_core_imports_without_pinocchio():
    code = (
        "import sys, wbcomp.control; "
        "heavy = [m for m in ('pinocchio', 'placo', 'matplotlib', 'meshcat') if m in sys.modules]; "
        "print(heavy); sys.exit(1 if heavy else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_version_is_a_string():
    assert isinstance(wbcomp.__version__, str) and wbcomp.__version__.count(".") == 2


def test_all_lists_exactly_the_eager_and_lazy_names():
    eager = {n for n in vars(wbcomp) if not n.startswith("_") and n[0].isupper()}
    eager -= {"Any"}
    assert set(wbcomp.__all__) == eager | set(wbcomp._EXPORTS) | {"__version__"}
