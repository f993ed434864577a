"""strainwave: strain wave gear design from tooth-profile theory to machinable solids.

The math lives in :mod:`strainwave.profiles` (numpy/scipy only), the solids in
:mod:`strainwave.cad` and the files, reports and command line in :mod:`strainwave.export`.
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
