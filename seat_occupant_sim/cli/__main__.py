"""`python -m seat_occupant_sim.cli` runs the seat-occupant command."""

import sys

from seat_occupant_sim.cli import main

sys.exit(main())
