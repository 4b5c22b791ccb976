"""Sphinx configuration: the API reference from the numpydoc docstrings (``python -m sphinx -W docs out``)."""
project = "stickslip"
author = "stickslip developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "none"
autodoc_default_options = {"members": False}
html_theme = "alabaster"
exclude_patterns = ["_build"]
nitpicky = False
