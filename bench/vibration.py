"""Part 4: vibration restraint on the belt model (filled in when servotraj.belt lands)."""
