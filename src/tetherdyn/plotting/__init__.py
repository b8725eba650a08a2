"""Figures (matplotlib, object API) and the interactive 3-D view (:mod:`.view3d`, plotly)."""
