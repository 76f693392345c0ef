"""``python -m experiments.cli``: the ``tendon-cosim`` command line."""

from experiments.cli import main

main()
