"""strainwave.cad: flexspline and circular-spline solids (build123d) and interference checks
(manifold3d). Imports flow export -> cad -> profiles; nothing here is imported by profiles."""

__all__: list[str] = []
