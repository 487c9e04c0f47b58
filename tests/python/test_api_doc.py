"""The Python reference (docs/guide/python-api.md) is what the docstrings say today."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_the_reference_is_generated_from_the_current_docstrings():
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "python_api_doc.py")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    committed = (ROOT / "docs" / "guide" / "python-api.md").read_text()
    assert p.stdout == committed, "docs/guide/python-api.md is stale: regenerate it with scripts/python_api_doc.py"


def test_every_public_function_has_a_docstring():
    import inspect

    import demla

    for mod in (demla, demla.compare, demla.ensemble, demla.runfile, demla.record):
        for n, v in vars(mod).items():
            if not n.startswith("_") and inspect.isfunction(v) and v.__module__ == mod.__name__:
                assert v.__doc__, f"{mod.__name__}.{n} has no docstring"
