"""The property-file family: ``.tir`` files and TOML parameter files.

:mod:`~tyrefit.io.tir.document` parses and edits the TeimOrbit text losslessly;
:mod:`~tyrefit.io.tir.dialects` describes a family of ``.tir`` spellings;
:mod:`~tyrefit.io.tir.mf` holds the Magic Formula dialect table;
:mod:`~tyrefit.io.tir.units` converts ``[UNITS]`` to SI;
:mod:`~tyrefit.io.tir.tir` chooses the dialect of a file, reads and writes it;
:mod:`~tyrefit.io.tir.toml_props` reads and writes TOML property files;
:mod:`~tyrefit.io.tir.lint` and :mod:`~tyrefit.io.tir.mf_lint` check them.
:mod:`tyrefit.io.property_files` picks between ``.tir`` and TOML by file.
"""
