"""``python -m jumpilc_core``: the jumpilc command line."""

from .cli import main

raise SystemExit(main())
