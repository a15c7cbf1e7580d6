"""``python -m vehicle_roll_sim.cli`` runs ``vrs``."""

from vehicle_roll_sim.cli import main

raise SystemExit(main())
