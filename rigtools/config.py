"""Named defaults: every tunable number of the package, in one table.

The pattern is python-control's ``config.defaults``: each module declares the
numbers it may be tuned by in a dict of dotted names (``"kind.servo.min_samples"``)
and registers it here when it is imported; functions read them through
:func:`get` (or a keyword argument that overrides them), never as literals.
:func:`reset` restores the registered values, which the tests' fixture does
after any test that edits them.

Typical use::

    import rigtools
    rigtools.config.defaults["diagnosis.alpha"]          # read
    rigtools.config.defaults["diagnosis.alpha"] = 0.05   # change for this session
    rigtools.config.reset()                              # back to the registered values
"""
from __future__ import annotations

from collections.abc import Mapping

__all__ = ["defaults", "register", "get", "reset"]

#: The current value of every named default, by dotted name.
defaults: dict[str, object] = {}
_registered: dict[str, object] = {}


def register(table: Mapping[str, object]) -> Mapping[str, object]:
    """Declare a module's named defaults.

    Parameters
    ----------
    table : mapping
        Dotted names (``"module.name"``) to their default values.  A name may be
        registered once; registering it again with another value is refused.

    Returns
    -------
    mapping
        ``table`` itself, so that a module can write ``_DEFAULTS = register({...})``.
    """
    for name, value in table.items():
        if not isinstance(name, str) or "." not in name:
            raise ValueError(f"config.register: a default's name must be dotted (module.name), got {name!r}")
        if name in _registered and _registered[name] != value:
            raise ValueError(f"config.register: {name!r} is already registered with {_registered[name]!r}")
        _registered[name] = value
        defaults.setdefault(name, value)
    return table


def get(name: str, value=None):
    """The value to use for the default ``name``: ``value`` if given (not None), else the table's.

    Parameters
    ----------
    name : str
        A registered dotted name.
    value : object, optional
        An explicit value from the caller, which wins over the table.

    Returns
    -------
    object
        ``value``, or ``defaults[name]``.
    """
    if value is not None:
        return value
    try:
        return defaults[name]
    except KeyError:
        raise KeyError(f"config.get: no default named {name!r} (known prefixes: "
                       f"{', '.join(sorted({k.rsplit('.', 1)[0] for k in defaults}))})") from None


def reset() -> None:
    """Restore every default to its registered value.

    Returns
    -------
    None
    """
    defaults.clear()
    defaults.update(_registered)
