"""``python -m studies.ik_benchmark`` = ``cgactl ik-benchmark``."""

from cgactl.studies.ik_benchmark.cli import main

raise SystemExit(main())
