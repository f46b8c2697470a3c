"""Where drake_contact's own model files live, and how a Drake parser finds them.

Every model drake_contact loads ships in its ``models/`` folder (a ROS-style package named
``drake_contact``), so nothing is downloaded at run time: URLs read ``package://drake_contact/...``.
"""

import contextlib
import functools
import os
from pathlib import Path

PACKAGE_NAME = "drake_contact"

#: Set-up 2's panel: the committed mesh of ``law.surfaces.FENDER`` (``scenario.fender`` writes it),
#: loaded through its model file.
FENDER_MESH = "fender.obj"
FENDER_MODEL = "fender.sdf"


def models_dir() -> Path:
    """The folder holding ``package.xml`` and the model files.

    In a wheel the folder is ``drake_contact/models``; in a source checkout (an editable install)
    it is ``models/`` beside the package.
    """
    here = Path(__file__).resolve().parent
    for candidate in (here / "models", here.parent / "models"):
        if (candidate / "package.xml").is_file():
            return candidate
    raise FileNotFoundError(f"drake_contact models not found beside {here}")


def model_url(filename: str) -> str:
    """The ``package://`` URL of one of our model files."""
    return f"package://{PACKAGE_NAME}/{filename}"


def AddDrakeContactPackage(parser) -> None:
    """Registers the ``drake_contact`` package with a ``pydrake.multibody.parsing.Parser``."""
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(models_dir() / "package.xml"))


@contextlib.contextmanager
def package_map_networking_allowed():
    """Temporarily adds "package_map" to a restrictive DRAKE_ALLOW_NETWORK.

    With DRAKE_ALLOW_NETWORK=meshcat, Drake 1.51 cannot even construct a Parser: its default
    PackageMap registers the remote package drake_models with PackageMap::AddRemote(), which throws when
    package_map networking is disabled and the download cache holds no copy. Registering the
    remote downloads nothing; resolving it would, so MakeParser removes it right after. Drake's
    own builders that make a parser of their own (``ApplyDriverConfigs``'s control plant, which
    parses the arm's file by its path) are run inside it too.
    """
    old = os.environ.get("DRAKE_ALLOW_NETWORK")
    if old and "package_map" not in old.split(":"):  # unset or "" means: all allowed
        kept = [c for c in old.split(":") if c and c != "none"]
        os.environ["DRAKE_ALLOW_NETWORK"] = ":".join([*kept, "package_map"])
    try:
        yield
    finally:
        if old is not None:
            os.environ["DRAKE_ALLOW_NETWORK"] = old


def MakeParser(plant, scene_graph=None):
    """A ``Parser`` that knows ``package://drake_contact`` and cannot download anything.

    Drake's remote ``drake_models`` package is removed from its package map, so a stray reference to its
    downloadable models fails at once instead of reaching for the network.
    """
    from pydrake.multibody.parsing import Parser

    with package_map_networking_allowed():
        parser = Parser(plant) if scene_graph is None else Parser(plant, scene_graph)
    if parser.package_map().Contains("drake_models"):
        parser.package_map().Remove("drake_models")
    AddDrakeContactPackage(parser)
    return parser


def AddPackageModel(parser, filename: str):
    """``parser.AddModels(url=model_url(filename))`` for a model of ``drake_contact``'s package
    that refers to no other file (no mesh): parsed from its cached text, which SDFormat does much
    faster than parsing the file (a campaign worker builds two plants a run). Returns the model
    instances."""
    return parser.AddModelsFromString(_model_text(filename), Path(filename).suffix[1:])


@functools.cache
def _model_text(filename: str) -> str:
    return (models_dir() / filename).read_text()
