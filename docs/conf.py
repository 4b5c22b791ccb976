"""Sphinx configuration: getting started, how-tos and the reference of every public name with its
members, from the numpydoc docstrings (``python -m sphinx -W docs out``)."""
project = "stickslip"
author = "stickslip developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "none"
autodoc_default_options = {"members": True, "undoc-members": True}
html_theme = "alabaster"
exclude_patterns = ["_build"]
nitpicky = False
# numpydoc types such as "(plane state, value, direction, state)" make a cross-reference of each
# word; with members documented, words like "state" name attributes of several classes, and Sphinx
# warns that the reference is ambiguous.  Those words are prose, not references.
suppress_warnings = ["ref.python"]
