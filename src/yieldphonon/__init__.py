"""yieldphonon: phonons of a sheared athermal triangular crystal near yielding.

The package follows one data flow (see ``README.md``)::

    symbolic/  (SymPy derivation)  ->  codegen/  ->  numeric/_generated/  ->  numeric/

Importing :mod:`yieldphonon` or :mod:`yieldphonon.numeric` never imports SymPy.
"""

__version__ = "0.1.0"

from yieldphonon.errors import ParameterError

__all__ = ["ParameterError", "__version__"]
