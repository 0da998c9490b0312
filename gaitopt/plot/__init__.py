"""Figures of a saved gait result (the paper's Figs. 4-8), drawn from the result JSON alone.

``gaitopt plot RESULT.json [--out DIR]`` writes, for ``<stem>.json``:

* ``<stem>_stick``   stick diagram, sagittal and frontal views (Fig. 4)
* ``<stem>_grf``     ground reaction force components and the weight mg (Fig. 5)
* ``<stem>_zmp``     ZMP path inside the stance-foot outline (Fig. 6)
* ``<stem>_torques`` the 14 joint torques with their +-limits (Fig. 7)
* ``<stem>_angles``  the 15 joint angles with their limits (Fig. 8)

each as ``.png`` and ``.pdf``. No submodule is imported here: matplotlib and pinocchio are loaded only
when figures are drawn (see :mod:`gaitopt.plot.cli`).
"""
