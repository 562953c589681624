"""Contact models behind one interface (:class:`ContactModel`), chosen by ``contact.model``.

Registered: ``point`` (:class:`PointContact`) and ``soft_finger`` (:class:`SoftFingerContact`).
A new model is a module here and one entry in :data:`CONTACT_MODELS` (``docs/architecture.md``).
"""

from __future__ import annotations

from ..contact import assemble
from ..errors import ConfigError, UnknownNameError
from .base import ContactModel
from .point import PointContact
from .soft_finger import DEFAULT_TORSION, SoftFingerContact

#: name -> model class
CONTACT_MODELS: dict[str, type[ContactModel]] = {
    PointContact.name: PointContact,
    SoftFingerContact.name: SoftFingerContact,
}


def make_contact_model(name: str = "point", **parameters) -> ContactModel:
    """The registered model ``name`` with ``parameters`` (e.g. ``mu``, ``num_edges``, ``torsion``).

    Raises:
        UnknownNameError: ``name`` is not registered (the error lists the models).
        ConfigError: a parameter the model does not take.
    """
    if name not in CONTACT_MODELS:
        raise UnknownNameError("contact model", name, CONTACT_MODELS)
    cls = CONTACT_MODELS[name]
    from dataclasses import fields

    valid = {f.name for f in fields(cls)}
    unknown = sorted(set(parameters) - valid)
    if unknown:
        raise ConfigError(
            f"contact model {name!r} takes no parameter {unknown[0]!r}; "
            f"its parameters: {', '.join(sorted(valid))}"
        )
    return cls(**parameters)


__all__ = [
    "CONTACT_MODELS",
    "DEFAULT_TORSION",
    "ContactModel",
    "PointContact",
    "SoftFingerContact",
    "assemble",
    "make_contact_model",
]
