"""The VR demonstrator: a simulated person sets a breakfast table and legacy RobCoG/USemLog logs are written.

Modules: :mod:`~sim.vr.kitchens` (kitchen layouts), :mod:`~sim.vr.objects` (object models, grasp
faces), :mod:`~sim.vr.vrlog` (EventData, RawData and SemanticMap writers, ids),
:mod:`~sim.vr.profile` (the ranges the person's choices are drawn from), :mod:`~sim.vr.motion`
(motion profiles, walking paths), :mod:`~sim.vr.demonstrator` (one episode), :mod:`~sim.vr.batches`
(episode batches). It imports :mod:`kb.pose` and :mod:`sim._common` only.
"""
__all__: list[str] = ["kitchens", "objects", "vrlog", "profile", "motion", "demonstrator", "batches"]
