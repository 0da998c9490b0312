"""Speed sweeps: each gait solved over a range of speeds with continuation and multi-start, its maximum
speed found by bisection, the points written to a tidy, resumable CSV (``gaitopt sweep``), and the
paper's Figs. 9 and 10 and claims drawn from it (``gaitopt plot-sweep``, ``gaitopt report``)."""
