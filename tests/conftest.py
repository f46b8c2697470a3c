import importlib.util
import os
import sys
from pathlib import Path

import pytest

# Any accidental download of a remote Drake package fails at once; a localhost Meshcat still works.
os.environ["DRAKE_ALLOW_NETWORK"] = "meshcat"
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def make_results():
    """``docs/make_results.py``, the script of the results, imported as a module."""
    path = Path(__file__).resolve().parent.parent / "docs" / "make_results.py"
    spec = importlib.util.spec_from_file_location("make_results", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module
