"""Python tools for the coverage drones' LCM logs.

covplot    episode length (or steps/optimal, or greedy success) per episode,
           of runs, seeds or a sweep's configurations
covshow    the field with the drones' camera footprints at one episode
covreport  Markdown table of convergence over seeds, per experiment
covmonitor live progress of a run from the COV_EPISODE messages on LCM
covsweep   a grid of configurations x seeds over the cores (or a Dask cluster)
covexport  per-episode scalars as CSV, of runs, seeds or a sweep
covanim    a covrun run's episode, step by step, as a GIF

Logs are read with lcm.EventLog; the message classes are the ones lcm-gen
generates at build time (see covtools.lcmtypes). Every log describes its run
in its first COV_RUN message (covtools.runinfo): the tools read nothing else.
"""

__version__ = "0.1.0"
