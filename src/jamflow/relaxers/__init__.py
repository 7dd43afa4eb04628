"""The relaxers of a quasi-static strain step, one module per relaxer (field ``relax``).

Every module of this package except :mod:`~jamflow.relaxers.base` defines a ``RELAXER``
(:class:`~jamflow.relaxers.base.Relaxer`) and is registered under its name: a new relaxer is a
new module here (plus its test). :func:`get` looks one up; an unknown name is an error that
names the key ``relax`` and the known relaxers.
"""

from __future__ import annotations

import importlib
import pkgutil

from jamflow.relaxers.base import DAMPED_RELAX_DT_PRODUCT, RELAX_DT_FRACTION, Relaxer

__all__ = ["DAMPED_RELAX_DT_PRODUCT", "RELAX_DT_FRACTION", "REGISTRY", "Relaxer", "get",
           "names"]


def _discover() -> dict[str, Relaxer]:
    out: dict[str, Relaxer] = {}
    for mod in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if mod.name == "base":
            continue
        relaxer = importlib.import_module(f"{__name__}.{mod.name}").RELAXER
        if relaxer.name in out:
            raise RuntimeError(f"relaxer {relaxer.name!r} is defined twice")
        out[relaxer.name] = relaxer
    return out


#: name -> relaxer, every module of this package
REGISTRY: dict[str, Relaxer] = _discover()


def names() -> tuple[str, ...]:
    """The registered relaxer names, sorted."""
    return tuple(sorted(REGISTRY))


def get(name: str) -> Relaxer:
    """The relaxer ``name``; ValueError naming the key ``relax`` when there is none.

    Parameters
    ----------
    name : str
        A relaxer name (:func:`names`).

    Returns
    -------
    Relaxer
        The relaxer.

    Raises
    ------
    ValueError
        If there is none of that name.
    """
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"relax = {name!r} is not a relaxer; the key 'relax' must be one of "
                         f"{', '.join(map(repr, names()))}") from None
