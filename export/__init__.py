"""strainwave.export: design files, reports, plots and the ``strainwave`` command line."""

__all__: list[str] = []
