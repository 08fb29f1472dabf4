"""`python -m seat_occupant_sim.cli` runs the seat-occupant command."""

from seat_occupant_sim.cli import run

run()
