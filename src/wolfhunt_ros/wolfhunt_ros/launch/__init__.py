"""``wolfhunt-demo`` (``run_demo.sh``): the node graph as separate processes, supervised.

:mod:`.demo` is the command line and the run's report, :mod:`.supervisor` starts, watches
and stops the processes and applies ``--on-node-exit``, :mod:`.processes` forks them and
sets their scheduling, :mod:`.picture` draws ``hunt.png`` in a child while the hunt runs.
It may import every other room (the nodes as modules it starts, the tools it runs); nothing
imports it: it is the top of the package.
"""
