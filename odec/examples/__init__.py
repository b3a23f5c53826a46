"""Example data shipped with odec: five real CT-scanned sand grains (VCCTL shape set MA106A-1-fine, MIT licence;
provenance and licence in ``odec/examples/vcctl-ma106a-fine/``), loadable by name.

>>> from odec.examples import example_grain_names, example_grain_path
>>> example_grain_names()[0]
'ma106a-00002'
>>> example_grain_path("ma106a-00002").name
'MA106A-1-fine-anm-00002.dat'

On the command line, ``example:NAME`` stands for the file wherever odec takes a grain file, e.g.
``odec describe example:ma106a-00002`` or ``odec clump example:ma106a-00013 -o grain13``.
"""

from importlib import resources
from pathlib import Path

from ..errors import InputError

_FOLDER = "vcctl-ma106a-fine"
_GRAINS = {f"ma106a-{n}": f"MA106A-1-fine-anm-{n}.dat" for n in ("00002", "00004", "00005", "00013", "00017")}
PREFIX = "example:"


def example_grain_names():
    """Names of the example grains that ship with odec, sorted.

    Returns
    -------
    list of str

    Examples
    --------
    >>> example_grain_names()
    ['ma106a-00002', 'ma106a-00004', 'ma106a-00005', 'ma106a-00013', 'ma106a-00017']
    """
    return sorted(_GRAINS)


def example_grain_path(name):
    """The file (a VCCTL spherical-harmonic ``.dat``) of the example grain called ``name``.

    Parameters
    ----------
    name : str
        One of `example_grain_names`.

    Returns
    -------
    path

    Raises
    ------
    InputError
        For an unknown name, listing the known ones.

    Examples
    --------
    >>> example_grain_path("ma106a-00002").name
    'MA106A-1-fine-anm-00002.dat'
    """
    if name not in _GRAINS:
        raise InputError(f"no example grain called {name!r}; the examples are: {', '.join(example_grain_names())}")
    return Path(str(resources.files(__name__).joinpath(_FOLDER, _GRAINS[name])))


def resolve_input(argument):
    """A command-line input: ``example:NAME`` becomes the example grain's file; anything else is returned as is.

    Parameters
    ----------
    argument : str or path

    Returns
    -------
    str or path

    Examples
    --------
    >>> resolve_input("example:ma106a-00002").endswith("MA106A-1-fine-anm-00002.dat")
    True
    >>> resolve_input("grain.stl")
    'grain.stl'
    """
    text = str(argument)
    return str(example_grain_path(text[len(PREFIX):])) if text.startswith(PREFIX) else argument
