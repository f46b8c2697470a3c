"""Where drake_contact's own model files live, and how a Drake parser finds them.

Every model drake_contact loads ships in its ``models/`` folder (a ROS-style package named
``drake_contact``), so nothing is downloaded at run time: URLs read ``package://drake_contact/...``.
"""

from pathlib import Path

PACKAGE_NAME = "drake_contact"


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
