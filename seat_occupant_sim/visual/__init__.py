"""Pictures of the occupant: markers for RViz/Foxglove and the drive report."""
