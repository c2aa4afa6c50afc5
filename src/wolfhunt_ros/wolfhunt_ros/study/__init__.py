"""The study: ``wolfhunt-experiments``, its sweeps, the results and sensitivity pages.

It runs the core headless, many times (:mod:`.experiments`, on local processes or a Dask
cluster, :mod:`.cluster`), keeps one typed row per run (:mod:`.runs`), sweeps parameters
(:mod:`.sweep`) and writes the generated pages (:mod:`.report`, :mod:`.sensitivity`). It
imports the core and ``cli`` only: no ROS, not even through another room, so that a study
runs wherever NumPy does.
"""
