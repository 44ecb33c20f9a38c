"""Studies of jumpilc (``studies/README.md``): each script writes its numbers to ``studies/results/NAME.md`` through
:mod:`studies.results_file`, never into a docstring."""
