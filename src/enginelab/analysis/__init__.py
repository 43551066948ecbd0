"""What is done with a model: runs of scenarios and drive cycles, trim and linearisation, periodic
running, heat-release analysis, engine maps, effects of small changes and the ideal cycles."""
