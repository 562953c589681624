"""pinograsp: grasp synthesis and optimisation for multi-fingered hands on triangle meshes."""

from importlib.metadata import PackageNotFoundError, version

from .contact_models import make_contact_model
from .errors import PinograspError
from .hand_loading import available_hands, load_hand
from .hands import Hand
from .objectives import Objective
from .objects import GraspObject, available_objects, load_object
from .spatial import PalmPose

try:
    __version__ = version("pinograsp")
except PackageNotFoundError:  # a source checkout that is not installed
    __version__ = "0.0.0+unknown"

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
