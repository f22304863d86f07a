"""``python -m tyrefit``: the same as the ``tyrefit`` command."""

from tyrefit.cli.main import main

main()
