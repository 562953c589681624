"""pinograsp: grasp synthesis and optimisation for multi-fingered hands on triangle meshes.

The public names below are imported on first use (PEP 562), so that ``pinograsp --help`` and
other light commands do not load Pinocchio, coal and trimesh.
"""

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version

from .errors import PinograspError

try:
    __version__ = version("pinograsp")
except PackageNotFoundError:  # a source checkout that is not installed
    __version__ = "0.0.0+unknown"

#: public name -> the module that defines it
_LAZY = {
    "GraspObject": ".objects",
    "Hand": ".hands",
    "Objective": ".objectives",
    "PalmPose": ".spatial",
    "available_hands": ".hand_loading",
    "available_objects": ".objects",
    "load_hand": ".hand_loading",
    "load_object": ".objects",
    "make_contact_model": ".contact_models",
}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pinograsp' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "GraspObject",
    "Hand",
    "Objective",
    "PalmPose",
    "PinograspError",
    "__version__",
    "available_hands",
    "available_objects",
    "load_hand",
    "load_object",
    "make_contact_model",
]
