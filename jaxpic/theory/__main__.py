"""``python -m jaxpic.theory``: print the paper's table (:func:`jaxpic.theory.main`)."""

from .table import main

main()
