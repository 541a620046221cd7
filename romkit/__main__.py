"""``python -m romkit``: the `romkit` command line."""

from romkit.cli import main

raise SystemExit(main())
